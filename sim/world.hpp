#pragma once
/// @file
/// The ODE plant: the Aliengo trunk with 4 x (hip, thigh, calf) torque-driven
/// hinges, the one-joint arm, boxes the gripper can attach to, and an
/// optional latched door. Fixed 1 ms step, single-threaded, fixed creation
/// order, so two runs from the same configs and inputs give the same bits.
///
/// Conventions follow RobotModel: legs FR, FL, RR, RL; hip about body x,
/// thigh and calf about body y; q = 0 is a straight leg pointing down;
/// positive thigh swings the foot backward; the arm hinge at arm.mount_m is
/// about body y with q = 0 forward and q > 0 lowering the gripper.
///
/// Body origins sit at the centres of mass (ODE requires it). The hip link's
/// centre of mass is placed on the hip joint, thigh and calf at mid-link, the
/// foot mass is lumped into the calf at the foot centre.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "locoman/config/robot_config.hpp"
#include "locoman/core/tick.hpp"
#include "locoman/model/robot_model.hpp"
#include "locoman/runtime/cycle_records.hpp"
#include "locoman/config/world_config.hpp"

namespace locoman::sim {

/// The fixed simulator step (the controller's 1 kHz base tick).
constexpr double kStepSeconds = kTickSeconds;

/// A rigid body's state in the world frame.
struct BodyState {
  Vec3 position_m = Vec3::Zero();
  Quat orientation = Quat::Identity();  ///< body-to-world
  Vec3 velocity_mps = Vec3::Zero();
  Vec3 omega_radps = Vec3::Zero();
};

struct BoxSensor {
  BodyState state;
  bool attached = false;               ///< held by the gripper
};

struct DoorSensor {
  bool present = false;
  double angle_rad = 0.0;              ///< > 0: open (swung away from the robot side)
  double velocity_radps = 0.0;
  double handle_angle_rad = 0.0;       ///< > 0: turned (lever tip down)
  double handle_velocity_radps = 0.0;
  bool latched = false;
  bool handle_attached = false;        ///< held by the gripper
  bool robot_frame_contact = false;    ///< a robot part (feet, trunk, arm) touched the door frame in the last step
  std::uint64_t robot_frame_contact_ticks = 0;  ///< steps with such contact since construction
};

/// Everything the simulator measures after a step (ground truth and sensors).
struct Sensors {
  std::uint64_t tick = 0;              ///< steps taken since construction
  double time_s = 0.0;
  LegJointArray q_rad{};               ///< leg-major: FR hip, thigh, calf, FL ...
  LegJointArray qd_radps{};
  LegJointArray tau_nm{};              ///< actuator torque applied in the last step (after saturation)
  double arm_q_rad = 0.0;
  double arm_qd_radps = 0.0;
  double arm_tau_nm = 0.0;             ///< arm actuator torque applied in the last step
  ImuReading imu;                      ///< trunk IMU at the trunk centre (noise-free)
  BodyState base;                      ///< ground-truth trunk-centre state
  Vec3 base_rpy_rad = Vec3::Zero();    ///< ZYX Euler angles of base.orientation
  std::array<bool, kNumLegs> foot_contact{};           ///< foot touched anything in the last step
  std::array<Vec3, kNumLegs> foot_force_world_n{};     ///< total contact force on each foot
  std::array<Vec3, kNumLegs> foot_position_world_m{};  ///< foot sphere centres
  Vec3 gripper_position_world_m = Vec3::Zero();
  int num_boxes = 0;
  std::array<BoxSensor, kMaxBoxes> boxes{};
  DoorSensor door;
};

/// What the gripper holds.
enum class AttachTarget : std::int32_t { kNone = 0, kBox = 1, kHandle = 2 };

/// Raw ODE body state, bit for bit (the rotation matrix is kept alongside the
/// quaternion so that a restore does not re-derive, and so re-round, either).
struct BodyRecord {
  std::array<double, 3> position{};
  std::array<double, 4> quaternion{};  ///< ODE order w, x, y, z
  std::array<double, 12> rotation{};   ///< ODE dMatrix3 (3 x 4, row-major)
  std::array<double, 3> linear_velocity{};
  std::array<double, 3> angular_velocity{};
};

/// The full simulator state: restore() + continue is bit-identical to an
/// uninterrupted run. Bodies are in creation order: trunk, per leg hip,
/// thigh, calf, arm, boxes, door, handle.
struct Snapshot {
  std::uint64_t tick = 0;
  std::vector<BodyRecord> bodies;
  LegJointArray leg_torque_nm{};
  double arm_torque_nm = 0.0;
  Vec3 external_force_n = Vec3::Zero();
  Vec3 external_torque_nm = Vec3::Zero();
  std::int64_t external_force_steps = 0;
  double door_torque_nm = 0.0;
  std::int64_t door_torque_steps = 0;
  double handle_torque_nm = 0.0;
  std::int64_t handle_torque_steps = 0;
  bool latched = false;
  AttachTarget attach_target = AttachTarget::kNone;
  std::int32_t attach_box = -1;
  BodyRecord attach_arm_pose;          ///< arm and target poses when the attachment was made
  BodyRecord attach_target_pose;
  std::uint32_t rng_seed = 0;          ///< dRandGetSeed() of this world's generator stream
  std::array<double, 3> previous_base_velocity{};
  std::array<double, 3> base_acceleration{};
  std::array<bool, kNumLegs> foot_contact{};
  std::array<Vec3, kNumLegs> foot_force_world_n{};
  bool robot_frame_contact = false;
  std::uint64_t robot_frame_contact_ticks = 0;
};

/// A snapshot as bytes (for files and logs): magic "LMSIMSN1", then every
/// field in a fixed order, native byte order (little-endian on x86-64).
/// stateHash() is the FNV-1a 64 of exactly these bytes.
std::vector<std::uint8_t> encodeSnapshot(const Snapshot& snapshot);
/// Inverse of encodeSnapshot; truncated, oversized or foreign data is a locoman::Error.
Snapshot decodeSnapshot(const std::vector<std::uint8_t>& bytes);

class World {
 public:
  /// Builds the robot (standing straight-legged at the origin, q = 0) and the
  /// world objects. Throws locoman::Error on inconsistent configuration.
  World(const RobotConfig& robot, const WorldConfig& world);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Places the robot at rest: base pose, leg joint angles, arm angle. Joint
  /// angles outside the limits are an error.
  void setInitialPose(const BasePose& base, const LegJointArray& q_rad, double arm_q_rad);
  /// Trunk-centre height at which, with level trunk and these joint angles,
  /// the lowest foot sphere just touches the ground.
  double groundTouchHeight(const LegJointArray& q_rad) const;

  /// Leg actuator torques, held until the next call; each is saturated at its
  /// configured limit. Non-finite values are an error.
  void setLegTorques(const LegJointArray& tau_nm);
  /// Arm actuator torque, held until the next call; saturated at
  /// arm.actuator.torque_limit_nm.
  void setArmTorque(double tau_nm);
  /// A world-frame force at the trunk centre for the next `steps` steps (push
  /// tests). Replaces any wrench still running.
  void applyExternalForce(const Vec3& force_world_n, int steps);
  /// A world-frame force at the trunk centre plus a world-frame torque on the trunk.
  void applyExternalWrench(const Vec3& force_world_n, const Vec3& torque_world_nm, int steps);
  /// Test hooks: a torque about the door hinge (> 0 opens) or about the handle
  /// hinge (> 0 turns) for the next `steps` steps. Errors without a door.
  void applyDoorTorque(double tau_nm, int steps);
  void applyHandleTorque(double tau_nm, int steps);

  /// Rigidly attaches box `box_index` to the arm link at the current relative
  /// pose. Returns false (and attaches nothing) if the gripper point is more
  /// than gripper.attach_max_distance_m from the box surface or something is
  /// already held. A bad index is an error.
  bool attach(int box_index);
  /// Same for the door handle lever.
  bool attachHandle();
  /// Lets go of whatever is held (no-op if nothing).
  void release();
  AttachTarget attachTarget() const { return attach_target_; }

  /// Advances 1 ms. Throws locoman::Error if the state becomes non-finite.
  void step();
  const Sensors& sensors() const { return sensors_; }
  std::uint64_t tick() const { return tick_; }

  Snapshot snapshot() const;
  /// Restores a snapshot taken from a world built from the same configs.
  void restore(const Snapshot& snapshot);
  /// FNV-1a 64 over the full state (encodeSnapshot(snapshot())), 16 hex digits.
  std::string stateHash() const;

  const RobotModel& model() const { return model_; }
  const RobotConfig& robotConfig() const { return model_.config(); }
  const WorldConfig& worldConfig() const { return config_; }
  int numBoxes() const { return static_cast<int>(config_.boxes.size()); }
  /// Index of the box called `name`; an unknown name is an error.
  int boxIndex(const std::string& name) const;
  /// Contacts created in the last step (all pairs).
  int lastContactCount() const { return last_contact_count_; }

 private:
  struct Ode;  // ODE handles, kept out of this header
  void buildRobot();
  void buildBoxes();
  void buildDoor();
  void buildContactPairs();
  void placeRobot(const BasePose& base, const LegJointArray& q, double arm_q);
  void updateLatch();
  void collide();
  void updateSensors();
  BodyRecord recordBody(int index) const;
  void writeBody(int index, const BodyRecord& r);
  bool gripperNear(int body_index, const Vec3& half_size) const;
  void makeAttachment();

  RobotModel model_;
  WorldConfig config_;
  std::unique_ptr<Ode> ode_;
  Sensors sensors_;
  std::uint64_t tick_ = 0;
  LegJointArray leg_tau_{};
  double arm_tau_ = 0.0;
  Vec3 external_force_ = Vec3::Zero();
  Vec3 external_torque_ = Vec3::Zero();
  std::int64_t external_force_steps_ = 0;
  double door_tau_ = 0.0;
  std::int64_t door_tau_steps_ = 0;
  double handle_tau_ = 0.0;
  std::int64_t handle_tau_steps_ = 0;
  bool latched_ = false;
  AttachTarget attach_target_ = AttachTarget::kNone;
  int attach_box_ = -1;
  BodyRecord attach_arm_pose_;
  BodyRecord attach_target_pose_;
  std::uint32_t rng_seed_ = 0;
  Vec3 prev_base_velocity_ = Vec3::Zero();
  Vec3 base_acceleration_ = Vec3::Zero();
  int last_contact_count_ = 0;
  bool frame_contact_ = false;
  std::uint64_t frame_contact_ticks_ = 0;
};

}  // namespace locoman::sim
