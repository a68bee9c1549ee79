#pragma once
/// @file
/// The view-data recorder: a CycleObserver that samples a simulated run at a
/// display rate and writes DIR/view.json, the data `locoman view` turns into a
/// self-contained HTML page (docs/viewer.md has the format).
///
/// Sampling: every `sample_every_ticks` ticks, and additionally on every tick
/// where the phase, the arm driver's state or fault flags, the MPC failure
/// count, the gripper attachment or the event mask changes (so phase changes
/// and faults appear at their exact tick), and the run's last cycle (so the
/// page ends at the final state).
///
/// Each sample holds what the page draws and plots, all positions computed
/// here with the model's kinematics (RobotModel) and the door geometry
/// (sim/door_geometry.hpp), so the page does no robot math of its own: base
/// pose, every leg's chain (hip, thigh joint, knee, foot) and the arm (hinge,
/// gripper) in the world, measured foot contact forces, box poses, door panel
/// and handle poses and angles, whole-robot CoM height, arm joint and torque
/// (as the driver decoded them from the motor's CAN replies, and the
/// simulator's truth), MPC status and counters, arm/CAN diagnostics, phase.
/// With a plan source (setPlan), also the MPC's first-step foot forces, its
/// predicted CoM positions over the horizon, its CoM-height and pitch
/// references and the manipulation force it was given.
///
/// Usage (before CycleLoop::run; the recorder, world and plan must outlive the run):
///   ViewRecorder view(plant.world(), {"walk", kViewSampleEveryTicks, tick_s, {"stand_up", ...}});
///   view.setPlan(&walk.lastMpcInput(), &walk.lastPlan(), mpc.horizon, mpc.dt_s);  // optional
///   view.setTrunkHeightReference(0.38);                                           // optional
///   view.reserve(ticks);                       // also widens the period of very long runs
///   loop.addObserver(&view);
///   loop.run();
///   view.write(out_dir + "/view.json");
/// onCycle() reads the records and the world's sensors (never writes them); it
/// allocates only if a run takes more samples than reserve() provided for.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "locoman/locomotion/leg_controller.hpp"
#include "locoman/mpc/convex_mpc.hpp"
#include "locoman/runtime/controller.hpp"
#include "sim/world.hpp"

namespace locoman::sim {

/// Default display rate: 50 Hz at the 1 kHz tick.
constexpr std::uint64_t kViewSampleEveryTicks = 20;
/// Periodic samples a run keeps at most (10 min at 50 Hz, about 25 MiB of view.json).
constexpr std::uint64_t kViewMaxPeriodicSamples = 30000;

struct ViewRecorderOptions {
  std::string scenario;                  ///< "stand", "walk", a mission name
  std::uint64_t sample_every_ticks = kViewSampleEveryTicks;
  double tick_s = kStepSeconds;
  std::vector<std::string> phase_names;  ///< index = CycleOutput::phase
  std::uint64_t max_periodic_samples = kViewMaxPeriodicSamples;
};

class ViewRecorder : public CycleObserver {
 public:
  /// `world` must outlive the recorder; the static geometry is taken from it here.
  ViewRecorder(const World& world, ViewRecorderOptions options);

  /// Optional: the controller's latest MPC input and plan (read at each sample;
  /// both must outlive the run). A plan with horizon 0 (none yet) is skipped.
  void setPlan(const MpcInput* input, const MpcOutput* plan, int horizon, double dt_s);
  /// Optional: a constant trunk-height reference (above the ground) for the plots.
  void setTrunkHeightReference(double height_m);
  /// Prepares for a run of `ticks`: widens the sample period if the run would
  /// take more than max_periodic_samples periodic samples (long runs stay a
  /// page a browser opens quickly), then preallocates the periodic samples
  /// and as many event samples again. Call before the run.
  void reserve(std::uint64_t ticks);
  /// The sample period in use (after reserve()).
  std::uint64_t sampleEveryTicks() const { return options_.sample_every_ticks; }

  void onCycle(const CycleInput& in, const SimTruth& truth, const CycleOutput& out) override;

  /// Samples in view.json: the ones taken, and the last cycle seen if it was not one of them.
  std::size_t samples() const { return samples_.size() + (has_tail_ ? 1 : 0); }
  /// view.json text.
  std::string json() const;
  /// Writes json() to `path`; throws Error on I/O failure.
  void write(const std::string& path) const;

 private:
  struct Sample {
    // Eigen's fixed vectors are not zeroed by {}: every array is filled here.
    Sample() {
      legs.fill(Vec3::Zero());
      foot_force.fill(Vec3::Zero());
      plan_force.fill(Vec3::Zero());
      plan_com.fill(Vec3::Zero());
      box_p.fill(Vec3::Zero());
      box_q.fill(Quat::Identity());
    }
    std::uint64_t tick = 0;
    int phase = 0;
    std::uint32_t events = 0;
    Vec3 base_p = Vec3::Zero();
    Quat base_q = Quat::Identity();
    Vec3 rpy = Vec3::Zero();
    std::array<Vec3, kNumLegs * 4> legs{};      ///< per leg: hip, thigh joint, knee, foot (world)
    Vec3 arm_hinge = Vec3::Zero(), gripper = Vec3::Zero();
    std::uint32_t contact_mask = 0;
    std::array<Vec3, kNumLegs> foot_force{};
    bool has_plan = false;
    std::array<Vec3, kNumLegs> plan_force{};
    std::array<Vec3, kMpcMaxHorizon> plan_com{};
    int plan_n = 0;
    Vec3 fm = Vec3::Zero();
    double com_z = 0.0, com_z_ref = 0.0, pitch_ref = 0.0;
    std::array<Vec3, kMaxBoxes> box_p{};
    std::array<Quat, kMaxBoxes> box_q{};
    std::uint32_t attached_mask = 0;            ///< bit i: box i held; bit 31: door handle held
    double object_z = 0.0;
    Vec3 door_p = Vec3::Zero(), handle_p = Vec3::Zero();
    Quat door_q = Quat::Identity(), handle_q = Quat::Identity();
    double door_angle = 0.0, handle_angle = 0.0;
    bool latched = false;
    double arm_q = 0.0, arm_tau = 0.0, arm_q_sim = 0.0, arm_tau_sim = 0.0;
    int mpc_status = 0, arm_state = 0;
    std::uint32_t mpc_solves = 0, mpc_failures = 0, arm_faults = 0, arm_replies_missed = 0;
  };
  bool wantSample(const CycleInput& in, const CycleOutput& out, std::uint32_t attached_mask) const;
  void record(const CycleInput& in, const SimTruth& truth, const CycleOutput& out, std::uint32_t attached_mask,
              Sample& x) const;

  const World& world_;
  ViewRecorderOptions options_;
  LegController mass_model_;  ///< only its whole-robot centre of mass is used
  const MpcInput* plan_input_ = nullptr;
  const MpcOutput* plan_ = nullptr;
  int plan_horizon_ = 0;
  double plan_dt_s_ = 0.0;
  double trunk_height_ref_m_ = 0.0;
  bool has_trunk_height_ref_ = false;
  std::vector<Sample> samples_;
  Sample tail_;            ///< the latest cycle when it was not sampled (the run's end, if it is the last)
  bool has_tail_ = false;
  bool have_last_ = false;
  int last_phase_ = 0, last_arm_state_ = 0;
  std::uint32_t last_arm_faults_ = 0, last_mpc_failures_ = 0, last_attached_ = 0;
};

}  // namespace locoman::sim
