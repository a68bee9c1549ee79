# A 3 kg box on flat ground in front of the robot (which starts at the origin
# facing +x). Contact and solver settings as in default.yaml.
contact:
  ground_friction: 0.8          # Coulomb mu of the ground (pair mu = min of both surfaces)
  robot_friction: 1.0           # feet, trunk, arm
  soft_erp: 0.2                 # contact error reduction per step
  soft_cfm: 1.0e-5              # contact softness; keeps four-foot stance well conditioned
  max_correcting_vel_mps: 0.5   # penetration is resolved no faster than this
  surface_layer_m: 0.001        # allowed resting penetration
  max_contacts_per_pair: 4      # box faces; a foot sphere gives one

solver:
  stepper: world_step           # world_step (exact LCP) | quick_step (iterative)
  quick_step_iterations: 50
  quick_step_sor_w: 1.3
  erp: 0.2
  cfm: 1.0e-9
  seed: 1                       # ODE generator seed (used by quick_step)

gripper:
  attach_max_distance_m: 0.05   # gripper point -> object surface for attach() to succeed

held_arm:                       # CAN-free arm fixture (HeldArmPlant)
  q_rad: 0.0
  kp_nm_per_rad: 60.0
  kd_nms_per_rad: 2.0

boxes:
  - name: payload
    mass_kg: 3.0
    size_m: [0.16, 0.16, 0.12]    # top face at 0.12 m: the gripper reaches it with q_arm about 1.0 at 0.38 m height
    position_m: [0.50, 0.0, 0.06]
    rpy_rad: [0.0, 0.0, 0.0]
    friction: 0.7
