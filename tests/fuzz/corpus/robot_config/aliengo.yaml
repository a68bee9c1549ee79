# Unitree Aliengo with a one-joint arm. SI units, REP-103 body frame
# (x forward, y left, z up, origin at the trunk centre).
# Leg figures: public Aliengo description (shared reference, section 2).
name: aliengo
gravity_mps2: 9.81

trunk:
  mass_kg: 11.644
  inertia_kgm2: [0.051944892, 0.24693924, 0.270948307]   # principal, about the trunk centre
  size_m: [0.647, 0.15, 0.112]                            # collision box

legs:
  # Front-right hip; the other three mirror it (FR, FL, RR, RL).
  hip_offset_m: [0.2407, -0.051, 0.0]
  hip_link_m: 0.0868          # lateral offset hip joint -> thigh joint
  thigh_length_m: 0.25
  calf_length_m: 0.25
  foot_radius_m: 0.0265
  hip:
    mass_kg: 1.993
    inertia_kgm2: [0.002903894, 0.004907517, 0.005586944]
    joint_limits_rad: [-0.873, 1.047]
    torque_limit_nm: 35.278
  thigh:
    mass_kg: 0.639
    inertia_kgm2: [0.005666803, 0.005847229, 0.000369811]
    joint_limits_rad: [-0.524, 3.927]
    torque_limit_nm: 35.278
  calf:
    mass_kg: 0.207
    inertia_kgm2: [0.006341369, 0.006355157, 0.000039188]
    joint_limits_rad: [-2.775, -0.611]
    torque_limit_nm: 44.4
  foot_mass_kg: 0.06
  joint_damping_nms: 0.05       # viscous friction in each leg joint (simulator)

# The custom one-joint arm (pitch axis at the trunk front). Geometry chosen
# here (the paper does not give it): an 8 kg payload held with the link
# horizontal needs 8*9.81*0.35 + 1.2*9.81*0.175 = 29.5 N m, 61 % of the
# 48 N m peak torque set below and 45 % of the AK10-9's +-65 N m CAN range.
arm:
  mount_m: [0.30, 0.0, 0.03]    # hinge axis position in the body frame
  link_length_m: 0.35           # hinge -> gripper point
  link_mass_kg: 1.2             # link + gripper, centre of mass at mid-link
  link_radius_m: 0.025          # collision / inertia cylinder
  joint_limits_rad: [-1.2, 1.9] # q = 0 points forward, q > 0 lowers the gripper
  joint_damping_nms: 0.1
  actuator:
    model: AK10-9
    can_id: 1                   # motor ID (command frames)
    master_id: 0                # ID the motor replies on
    torque_limit_nm: 48.0       # peak torque the driver may command
    position_range_rad: [-12.5, 12.5]
    velocity_range_radps: [-50.0, 50.0]
    torque_range_nm: [-65.0, 65.0]
    kp_range: [0.0, 500.0]
    kd_range: [0.0, 5.0]
