#pragma once
/// @file
/// The controller's view of the objects and the door, from the time-stamped
/// measurements of the CycleInput (deterministic, allocation-free, its whole
/// state in State).
///
///  - Each object keeps its latest measurement; its age is the tick minus
///    the capture tick (perception latency and dropouts make it grow), its
///    velocity the difference of the last two captures over their ticks.
///  - Holding: when the gripper reports it closed on something, the held
///    object is the tracked object whose grasp point (the controller's object
///    model, ObjectModel) is nearest the gripper point, within the grasp
///    distance plus the tracker's margin; none and a door in the mission:
///    the door handle. While held, an object's pose comes from the arm's
///    kinematics and the grasp (its pose relative to the arm link, fixed at
///    the grasp; source kKinematics, age 0), not from perception (which does
///    not see a held object).
///  - The door: latest angles, the rate from the last two captures.

#include <array>
#include <cstdint>

#include "locoman/core/field_visitor.hpp"
#include "locoman/model/robot_model.hpp"
#include "locoman/runtime/estimated_input.hpp"

namespace locoman {

/// What the tracker knows of an object (the controller's own model: mission belief).
struct TrackedObjectModel {
  Vec3 grasp_point_m = Vec3(0.0, 0.0, 0.05);  ///< box frame
};

struct ObservationTrackerConfig {
  int num_objects = 0;                        ///< <= kMaxObservedObjects
  std::array<TrackedObjectModel, kMaxObservedObjects> objects{};
  bool door = false;                          ///< the mission has a door (a hold without a box near: the handle)
  double grasp_distance_m = 0.04;             ///< robot.gripper.grasp_distance_m
  /// Added to the grasp distance when deciding what the gripper closed on
  /// (the tracked pose may be a few centimetres off: noise, latency).
  double grasp_margin_m = 0.05;
  double tick_s = 0.001;
};

class ObservationTracker {
 public:
  /// Held: -1 nothing; 0..: that object; kHeldHandle: the door handle.
  static constexpr std::int32_t kHeldHandle = -2;

  struct Object {
    bool seen = false;
    ObservationSource source = ObservationSource::kNone;
    std::uint64_t capture_tick = 0;
    Vec3 position_m = Vec3::Zero();
    Quat orientation = Quat::Identity();
    Vec3 velocity_mps = Vec3::Zero();
    Vec3 grasp_offset_m = Vec3::Zero();         ///< held: centre - gripper, arm-link frame
    Quat grasp_orientation = Quat::Identity();  ///< held: object-to-arm-link
  };
  struct Door {
    bool seen = false;
    ObservationSource source = ObservationSource::kNone;
    std::uint64_t capture_tick = 0;
    double angle_rad = 0.0;
    double handle_angle_rad = 0.0;
    double rate_radps = 0.0;
  };
  struct State {
    std::array<Object, kMaxObservedObjects> objects{};
    Door door;
    bool holding = false;      ///< the gripper's reading of the last tick
    std::int32_t held = -1;
  };

  ObservationTracker() = default;
  explicit ObservationTracker(const ObservationTrackerConfig& config) : config_(config) {}
  const ObservationTrackerConfig& config() const { return config_; }

  /// Updates from this tick's measurements and writes out.objects / out.door.
  /// `base`: the estimated base; `gripper_world_m` and `arm_q_rad`: the gripper
  /// point and arm angle from the arm's kinematics at that base.
  void update(const CycleInput& in, const BaseStateEstimate& base, double arm_q_rad, const Vec3& gripper_world_m,
              EstimatedInput& out);

  const State& state() const { return state_; }
  void setState(const State& s) { state_ = s; }
  void visitState(FieldVisitor& v);

 private:
  std::int32_t chooseHeld(const Vec3& gripper_world_m) const;

  ObservationTrackerConfig config_;
  State state_;
};

}  // namespace locoman
