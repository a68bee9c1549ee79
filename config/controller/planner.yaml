# Object manipulation planner (eq:obj_dyn): a linear MPC over the object's
# states with the robot MPC's horizon N and step dt (taken from mpc.yaml by
# the caller). Loaded strictly by loadPlannerConfig (planner/object_planner.hpp).
# Cost per step: position_weight (q - q_ref)^2 + velocity_weight (q_dot -
# q_dot_ref)^2 + force_weight |f - f_quasi_static|^2 (docs/planner.md).
planner:
  solver: own_active_set      # own_active_set | own | alglib | ipopt (cross-check)
  max_iterations: 100
  tolerance: 1.0e-9
  lift:                       # coordinate: grasp height (m)
    position_weight: 1.0e6    # m^-2
    velocity_weight: 1.0e3    # (m/s)^-2
    # N^-2, toward the object's weight. 1.0 (not 1e-4): a held object's
    # position is set by the arm, so the plan's force stays near the profile's
    # m (a + g) instead of correcting every millimetre within the horizon
    # (1e-4 made it switch between its bounds every cycle; docs/results.md E1).
    force_weight: 1.0
    vertical_force_min_n: 0.0 # the gripper holds; it does not push the object down
    vertical_force_max_n: 300.0
    lateral_force_max_n: 50.0
  carry:                      # coordinates: grasp x, y, z (m) along the gripper's planned path
    position_weight: 1.0e6
    velocity_weight: 1.0e3
    force_weight: 1.0         # as lift
    vertical_force_min_n: 0.0
    vertical_force_max_n: 300.0
    lateral_force_max_n: 100.0
  door:                       # coordinates: handle angle, door angle (rad)
    position_weight: 1.0e4    # rad^-2
    velocity_weight: 1.0e1    # (rad/s)^-2
    force_weight: 1.0e-4      # toward the force that balances the static hinge resistance
    handle_force_max_n: 40.0  # along the lever tip's tangent (push down only)
    push_force_max_n: 100.0   # along the door normal (push only)
