# Convex MPC for the door missions: config/controller/mpc.yaml with stiffer
# horizontal position tracking (state_weights below); everything else the same.
# Convex MPC (Di Carlo 2018) with the optional manipulation force of the
# loco-manipulation MPC. Loaded strictly by loadMpcConfig (mpc/convex_mpc.hpp).
mpc:
  horizon: 10                 # N steps
  dt_s: 0.05                  # prediction step; N * dt = 0.5 s as in the paper
  solve_every_ticks: 33       # about 30 Hz at the 1 kHz control rate
  # Q_r diagonal on [roll, pitch, yaw, x, y, z, wx, wy, wz, vx, vy, vz].
  # Tuned for the 24 kg Aliengo from the MIT Cheetah weights (shared
  # reference section 2: roll/pitch 0.25, alpha 4e-5, for a 9 kg robot): the
  # force weight shrinks about with 1/m^2, else the MPC trades height for
  # force magnitude (3 cm sag trotting in place); roll/pitch at 0.25 let the
  # trunk pitch 0.19 rad accelerating to 0.5 m/s (docs/locomotion.md).
  # Door missions (config/missions/open_door.yaml): x and y at 20 instead of 2.
  # The pose optimisation places the trunk horizontally (it rolls about the
  # held lever's axis, yaws with the door, walks along the push path); at 2 the
  # standing MPC leaves 5-10 cm offsets untracked (model bias wins), at 20 it
  # follows them (docs/missions.md, "open_door").
  state_weights: [5.0, 5.0, 10.0, 20.0, 20.0, 50.0, 0.0, 0.0, 0.3, 0.2, 0.2, 0.1]
  force_weight: 1.0e-5        # R_r = alpha I
  mu: 0.6                     # friction pyramid coefficient
  fz_min_n: 0.0
  fz_max_n: 250.0
  solver: own_active_set      # own_active_set | own (interior point) | alglib | ipopt (docs/performance.md)
  max_iterations: 50
  tolerance: 1.0e-9
  # Loco-manipulation MPC: f_m as QP variables fixed by f_m = f_m_des
  # (decision, the paper's eq:fm_constr) or eliminated (known_input). Both give
  # the same plan within 1e-9 (tests/unit/mpc_test.cpp); known_input costs
  # 2.3-2.8x less (docs/performance.md), which the 1 ms tick needs.
  manipulation_force: known_input
