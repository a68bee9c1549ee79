// locoman run MISSION.yaml: a scripted mission in simulation (ODE plant,
// arm over the virtual CAN bus), with the mission controller.

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "args.hpp"
#include "commands.hpp"
#include "hil/socketcan_arm_plant.hpp"
#include "locoman/arm/motor_model.hpp"
#include "locoman/config/config_node.hpp"
#include "locoman/config/robot_config.hpp"
#include "locoman/core/error.hpp"
#include "locoman/core/tick.hpp"
#include "locoman/mission/mission.hpp"
#include "locoman/model/robot_model.hpp"
#include "locoman/planner/object_planner.hpp"
#include "locoman/pose/pose_config.hpp"
#include "locoman/replay/controller_setup.hpp"
#include "locoman/replay/run_log_writer.hpp"
#include "locoman/manipulation/mission_controller.hpp"
#include "mission_run_end.hpp"
#include "locoman/runtime/monotonic_clock.hpp"
#include "locoman/runtime/output_dir.hpp"
#include "locoman/runtime/run_report.hpp"
#include "locoman/runtime/stand_controller.hpp"
#include "run_log_support.hpp"
#include "sensor_selection.hpp"
#include "sim/scenario.hpp"
#include "sim/view_recorder.hpp"

namespace locoman::cli {
namespace {

// Exit codes (README, args.hpp ExitCode): 0 success, 1 the mission failed, 2 bad input.
constexpr int kExitFailed = kExitRunFailed;

// Keys of --set that go to the configuration files this command loads itself.
const std::vector<std::string> kOwnConfigKeys = {"pose", "planner", "mission_controller", "sensors", "estimation"};

std::string fmt(double v, const char* f = "%.6g") {
  if (!std::isfinite(v)) return "null";
  char b[48];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

/// Per-phase and whole-run metrics from the record stream (outside the controller).
/// The whole-run metrics cover every tick of the run: the mission's, then the
/// post-mission hold's (mission_controller.run.post_mission_hold_s), which is
/// also judged against the last phase's abort limits (PostMission).
class MissionMetrics : public CycleObserver {
 public:
  // An error is measured only on ticks with a reference (referenced_ticks):
  // without one it is null in summary.json, never a made-up 0.
  struct PhaseStats {
    std::uint64_t referenced_ticks = 0;
    double max_height_error_m = 0.0;
    double max_pitch_error_rad = 0.0;
    double max_abs_pitch_rad = 0.0;
    double object_max_z_m = -1e9;
  };
  /// The cycle where the mission left `running` (a phase failed or was aborted): the event and what was measured.
  struct EndDetail {
    bool seen = false;
    MissionEvent event;
    BaseStateEstimate base;
    std::uint32_t arm_faults = 0;
    std::uint32_t planner_failures = 0, pose_failures = 0, mpc_failures = 0;
  };
  /// The ticks after the mission succeeded (the hold) and the first one that
  /// breached the last phase's abort limits (a fall after the mission).
  struct PostMission {
    bool started = false;
    std::uint64_t start_tick = 0;  ///< the first tick after the last phase's final tick
    std::uint64_t ticks = 0;
    std::uint64_t referenced_ticks = 0;
    double max_height_error_m = 0.0, max_pitch_error_rad = 0.0;
    bool fell = false;
    std::uint64_t fall_tick = 0;
    int limits_phase = -1;  ///< the phase whose abort limits were breached (the last one)
    MissionReason fall_reason = MissionReason::kNone;
    BaseStateEstimate fall_base;
  };
  MissionMetrics(const MissionController& mc, const Mission& mission, double ground_z_m)
      : mc_(mc), mission_(mission), phases_(mission.phases.size()), ground_z_m_(ground_z_m) {}

  void onCycle(const CycleInput& in, const SimTruth& truth, const CycleOutput& out) override {
    const MissionDiagnostics& m = out.diag.mission;
    for (const MissionEvent& e : mc_.lastRequest().events)
      if (!end_.seen && (e.kind == MissionEventKind::kPhaseFailed || e.kind == MissionEventKind::kPhaseAborted)) {
        end_.seen = true;
        end_.event = e;
        end_.base = truth.base;
        end_.arm_faults = out.diag.arm.fault_flags;
        end_.planner_failures = m.planner_failures;
        end_.pose_failures = m.pose_failures;
        end_.mpc_failures = out.diag.mpc.failures;
      }
    const auto status = static_cast<MissionStatus>(m.status);
    const bool valid_phase = m.phase >= 0 && m.phase < static_cast<int>(phases_.size());
    // A phase's own stats: the ticks it ran. The whole-run ones below: every tick.
    PhaseStats* p = valid_phase && status == MissionStatus::kRunning ? &phases_[static_cast<std::size_t>(m.phase)] : nullptr;
    // The hold: the cycles after the one whose guard ended the last phase (that
    // one is the mission's own, its fall rules checked by the state machine).
    PostMission* hold = status == MissionStatus::kSucceeded && succeeded_seen_ ? &post_ : nullptr;
    if (status == MissionStatus::kSucceeded) succeeded_seen_ = true;
    if (hold) {
      if (!post_.started) {
        post_.started = true;
        post_.start_tick = in.tick;
      }
      ++post_.ticks;
      // The run is judged as the mission: the last phase's fall limits hold on.
      const MissionReason fall =
          valid_phase ? fallLimitBreached(mission_.phases[static_cast<std::size_t>(m.phase)].abort, truth.base.position_m,
                                          truth.base.rpy_rad)
                      : MissionReason::kNone;
      if (!post_.fell && fall != MissionReason::kNone) {
        post_.fell = true;
        post_.fall_tick = in.tick;
        post_.limits_phase = m.phase;
        post_.fall_reason = fall;
        post_.fall_base = truth.base;
      }
    }
    const bool referenced = out.diag.loco.gait >= 0 && mc_.core().state().goal_phase;
    if (referenced) {
      const double ref_z = ground_z_m_ + m.ref_height_m;
      const double eh = std::abs(truth.base.position_m.z() - ref_z);
      const double ep = std::abs(truth.base.rpy_rad.y() - m.ref_pitch_rad);
      if (p) {
        p->max_height_error_m = std::max(p->max_height_error_m, eh);
        p->max_pitch_error_rad = std::max(p->max_pitch_error_rad, ep);
        p->max_abs_pitch_rad = std::max(p->max_abs_pitch_rad, std::abs(truth.base.rpy_rad.y()));
        ++p->referenced_ticks;
      }
      if (hold) {
        hold->max_height_error_m = std::max(hold->max_height_error_m, eh);
        hold->max_pitch_error_rad = std::max(hold->max_pitch_error_rad, ep);
        ++hold->referenced_ticks;
      }
      ++referenced_ticks_;
      max_height_error_m_ = std::max(max_height_error_m_, eh);
      max_pitch_error_rad_ = std::max(max_pitch_error_rad_, ep);
      min_ref_height_m_ = std::min(min_ref_height_m_, m.ref_height_m);
      max_abs_ref_pitch_rad_ = std::max(max_abs_ref_pitch_rad_, std::abs(m.ref_pitch_rad));
    }
    for (int i = 0; i < kMaxObservedObjects; ++i) {
      const ObjectObservation& o = truth.objects[static_cast<std::size_t>(i)];
      if (!o.valid) continue;
      auto& st = objects_[static_cast<std::size_t>(i)];
      st.seen = true;
      // The rise is measured from where the object was when it was grasped
      // (its rest height on whatever it lay on), not from where it spawned:
      // a box dropped from 5 m and then lifted shows the real lift.
      if (o.attached) {
        if (!st.was_attached) {
          st.attach_xy = o.position_m;
          st.grasp_z_m = o.position_m.z();
          st.grasped = true;
        }
        const Vec3 d = o.position_m - st.attach_xy;
        st.carry_m = std::max(st.carry_m, std::hypot(d.x(), d.y()));
        st.max_rise_m = std::max(st.max_rise_m, o.position_m.z() - st.grasp_z_m);
      }
      st.was_attached = o.attached;
      if (o.attached && p) p->object_max_z_m = std::max(p->object_max_z_m, o.position_m.z());
    }
    if (truth.door.valid) {
      door_max_rad_ = std::max(door_max_rad_, truth.door.angle_rad);
      door_contacts_ = truth.door_frame_contact_ticks;
    }
  }

  struct ObjectStats {
    bool seen = false, was_attached = false, grasped = false;
    Vec3 attach_xy = Vec3::Zero();
    double grasp_z_m = 0.0;                 ///< the object's height at the (latest) grasp
    double max_rise_m = 0.0, carry_m = 0.0;
    /// Above the height at the grasp, while held; NaN if never grasped.
    double rise() const { return grasped ? max_rise_m : NAN; }
    double carry() const { return grasped ? carry_m : NAN; }
  };
  const std::vector<PhaseStats>& phases() const { return phases_; }
  const ObjectStats& object(int i) const { return objects_[static_cast<std::size_t>(i)]; }
  const EndDetail& end() const { return end_; }
  const PostMission& postMission() const { return post_; }
  std::uint64_t referencedTicks() const { return referenced_ticks_; }
  // NaN when never measured (no tick with a reference, no door observation).
  double maxHeightError() const { return referenced_ticks_ ? max_height_error_m_ : NAN; }
  double maxPitchError() const { return referenced_ticks_ ? max_pitch_error_rad_ : NAN; }
  double minRefHeight() const { return referenced_ticks_ ? min_ref_height_m_ : NAN; }
  double maxAbsRefPitch() const { return referenced_ticks_ ? max_abs_ref_pitch_rad_ : NAN; }
  double doorMaxAngle() const { return door_max_rad_ > -1e8 ? door_max_rad_ : NAN; }
  std::uint64_t doorContacts() const { return door_contacts_; }

 private:
  const MissionController& mc_;
  const Mission& mission_;
  std::vector<PhaseStats> phases_;
  double ground_z_m_;
  std::array<ObjectStats, kMaxObservedObjects> objects_{};
  double max_height_error_m_ = 0.0, max_pitch_error_rad_ = 0.0;
  double min_ref_height_m_ = 1e9, max_abs_ref_pitch_rad_ = 0.0;
  double door_max_rad_ = -1e9;
  std::uint64_t door_contacts_ = 0;
  std::uint64_t referenced_ticks_ = 0;
  EndDetail end_;
  PostMission post_;
  bool succeeded_seen_ = false;
};

/// The terminal's progress line is redrawn this often (simulated time).
constexpr double kProgressEveryS = 0.25;
/// The bounded waits for the arm driver's disable sequence end this long after the disable was due.
constexpr double kArmDisableMarginS = 0.1;

/// One line per mission transition; on a terminal a progress line redrawn in place.
class TransitionPrinter : public CycleObserver {
 public:
  TransitionPrinter(const MissionController& mc, const Mission& mission, double tick_s, bool progress)
      : mc_(mc),
        mission_(mission),
        tick_s_(tick_s),
        progress_(progress),
        progress_every_ticks_(std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(kProgressEveryS / tick_s)))),
        wall0_ns_(monotonicClockNs()) {}
  void onCycle(const CycleInput& in, const SimTruth&, const CycleOutput&) override {
    for (const MissionEvent& e : mc_.lastRequest().events) {
      if (progress_) std::cout << "\r\033[K";
      std::cout << "t=" << fmt(static_cast<double>(e.tick) * tick_s_, "%8.3f") << " s  "
                << missionEventKindName(e.kind);
      if (e.phase >= 0 && e.phase < static_cast<int>(mission_.phases.size()))
        std::cout << "  phase " << e.phase << " " << mission_.phases[static_cast<std::size_t>(e.phase)].name;
      if (e.sub_phase != SubPhase::kNone) std::cout << " / " << subPhaseName(e.sub_phase);
      if (e.reason != MissionReason::kNone) std::cout << "  (" << missionReasonName(e.reason) << ")";
      if (e.safe_stop != SafeStopKind::kNone) std::cout << "  safe stop: " << safeStopKindName(e.safe_stop);
      std::cout << "\n";
    }
    if (progress_ && in.tick % progress_every_ticks_ == 0) {
      const double sim_s = static_cast<double>(in.tick) * tick_s_;
      const double wall_s = static_cast<double>(monotonicClockNs() - wall0_ns_) * 1e-9;
      const int ph = mc_.lastRequest().phase;
      std::cout << "\r\033[K  sim " << fmt(sim_s, "%.2f") << " s  phase "
                << (ph >= 0 && ph < static_cast<int>(mission_.phases.size()) ? mission_.phases[static_cast<std::size_t>(ph)].name
                                                                           : std::string("-"))
                << "  x" << fmt(wall_s > 0 ? sim_s / wall_s : 0.0, "%.2f") << " real time" << std::flush;
    }
  }
  void done() {
    if (progress_) std::cout << "\r\033[K" << std::flush;
  }

 private:
  const MissionController& mc_;
  const Mission& mission_;
  double tick_s_;
  bool progress_;
  std::uint64_t progress_every_ticks_;
  std::int64_t wall0_ns_;
};

double percentile(std::vector<std::int64_t> v, double q) {
  if (v.empty()) return NAN;  // no tick measured: null, not 0
  const auto k = static_cast<std::size_t>(std::min<double>(v.size() - 1, q * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return static_cast<double>(v[k]);
}

std::string phasesJson(const Mission& mission, const MissionState& st, const MissionMetrics& mm,
                       std::uint64_t last_tick, const std::string& cut_reason) {
  std::ostringstream s;
  s << "[";
  for (std::size_t i = 0; i < mission.phases.size(); ++i) {
    const ::locoman::Phase& p = mission.phases[i];
    const PhaseRecord* rec = nullptr;
    for (const PhaseRecord& r : st.outcomes)
      if (r.phase == static_cast<int>(i)) rec = &r;
    const bool active = !rec && st.phase == static_cast<int>(i) && st.status == MissionStatus::kRunning;
    // A phase still active when the run was cut (--max-seconds) was interrupted, not failed.
    std::string outcome = rec ? phaseOutcomeName(rec->outcome) : (active ? "interrupted" : "not_run");
    std::string reason = rec ? missionReasonName(rec->reason) : (active ? cut_reason : "");
    const MissionMetrics::PhaseStats& ps = mm.phases()[i];
    const bool measured = ps.referenced_ticks > 0;
    s << (i ? ",\n    " : "\n    ") << "{\"name\": " << jsonString(p.name) << ", \"type\": " << jsonString(phaseKindName(p.kind))
      << ", \"start_tick\": " << (rec ? std::to_string(rec->start_tick) : (active ? std::to_string(st.phase_entry_tick) : "null"))
      << ", \"end_tick\": " << (rec ? std::to_string(rec->end_tick) : (active ? std::to_string(last_tick) : "null"))
      << ", \"outcome\": " << jsonString(outcome) << ", \"reason\": " << jsonString(reason)
      << ", \"metrics\": {\"max_height_error_m\": " << jsonNumber(measured ? ps.max_height_error_m : NAN)
      << ", \"max_pitch_error_rad\": " << jsonNumber(measured ? ps.max_pitch_error_rad : NAN)
      << ", \"max_abs_pitch_rad\": " << jsonNumber(measured ? ps.max_abs_pitch_rad : NAN)
      << ", \"object_max_height_m\": " << jsonNumber(ps.object_max_z_m > -1e8 ? ps.object_max_z_m : NAN) << "}}";
  }
  s << "\n  ]";
  return s.str();
}

std::string phaseLabel(const Mission& mission, int phase) {
  if (phase < 0 || phase >= static_cast<int>(mission.phases.size())) return "the mission";
  const ::locoman::Phase& p = mission.phases[static_cast<std::size_t>(phase)];
  return "phase " + std::to_string(phase) + " '" + p.name + "' (" + phaseKindName(p.kind) + ")";
}

/// A fall rule's measured value against its limit, e.g. "|pitch| 0.650 rad above abort.max_abs_pitch_rad 0.6 rad".
std::string fallLimitText(MissionReason r, const AbortLimits& a, const BaseStateEstimate& base) {
  switch (r) {
    case MissionReason::kFallHeight:
      return "base height " + fmt(base.position_m.z(), "%.3f") + " m below abort.min_base_height_m " +
             fmt(a.min_base_height_m) + " m";
    case MissionReason::kFallRoll:
      return "|roll| " + fmt(std::abs(base.rpy_rad.x()), "%.3f") + " rad above abort.max_abs_roll_rad " +
             fmt(a.max_abs_roll_rad) + " rad";
    case MissionReason::kFallPitch:
      return "|pitch| " + fmt(std::abs(base.rpy_rad.y()), "%.3f") + " rad above abort.max_abs_pitch_rad " +
             fmt(a.max_abs_pitch_rad) + " rad";
    default: return missionReasonName(r);
  }
}

/// Why a run whose mission succeeded failed after it: the tick of the first
/// breach in the post-mission hold, how far into the hold, which limit, the value.
std::string fellAfterMissionReason(const Mission& mission, const MissionMetrics::PostMission& pm, double tick_s,
                                   double hold_s) {
  const ::locoman::Phase& p = mission.phases[static_cast<std::size_t>(pm.limits_phase)];
  return "fell_after_mission: at t=" + fmt(static_cast<double>(pm.fall_tick) * tick_s, "%.3f") + " s (tick " +
         std::to_string(pm.fall_tick) + "), " + fmt(static_cast<double>(pm.fall_tick - pm.start_tick) * tick_s, "%.3f") +
         " s into the post-mission hold (mission_controller.run.post_mission_hold_s " + fmt(hold_s) + " s) after " +
         phaseLabel(mission, pm.limits_phase) + ", the last, succeeded: " + missionReasonName(pm.fall_reason) + ": " +
         fallLimitText(pm.fall_reason, p.abort, pm.fall_base);
}

/// Why a mission failed, specifically: which phase (and sub-phase), when,
/// which rule, the measured value and its limit.
std::string failureReason(const Mission& mission, const MissionState& ms, const MissionMetrics& mm, double tick_s) {
  const MissionMetrics::EndDetail& e = mm.end();
  const int phase = e.seen ? e.event.phase : ms.phase;
  const MissionReason r = e.seen ? e.event.reason : ms.stop_reason;
  const ::locoman::Phase* p =
      phase >= 0 && phase < static_cast<int>(mission.phases.size()) ? &mission.phases[static_cast<std::size_t>(phase)] : nullptr;
  std::string s = phaseLabel(mission, phase) + " failed";
  if (e.seen) {
    s += " at t=" + fmt(static_cast<double>(e.event.tick) * tick_s, "%.3f") + " s";
    if (e.event.sub_phase != SubPhase::kNone) s += std::string(" in sub-phase ") + subPhaseName(e.event.sub_phase);
  }
  s += std::string(": ") + missionReasonName(r);
  switch (r) {
    case MissionReason::kTimeout:
      if (p) s += ": its success condition was not met within its timeout_s of " + fmt(p->timeout_s) + " s";
      break;
    case MissionReason::kFallHeight:
    case MissionReason::kFallRoll:
    case MissionReason::kFallPitch:
      if (p && e.seen) s += ": " + fallLimitText(r, p->abort, e.base);
      break;
    case MissionReason::kBaseEstimateInvalid: s += ": the base state estimate was not valid"; break;
    case MissionReason::kObservationLost:
      if (p)
        s += ": the observation the phase needs was older than its max_observation_age_s of " +
             fmt(p->max_observation_age_s) + " s for its timeout_s of " + fmt(p->timeout_s) + " s";
      break;
    case MissionReason::kArmFault:
      s += ": arm fault flags " + armFaultNames(e.seen ? e.arm_faults : 0);
      break;
    case MissionReason::kSolverFailures:
      s += ": consecutive solver failures reached safety.max_consecutive_solver_failures " +
           std::to_string(mission.safety.max_consecutive_solver_failures) + " (planner failures " +
           std::to_string(e.planner_failures) + ", pose failures " + std::to_string(e.pose_failures) +
           ", MPC failures " + std::to_string(e.mpc_failures) + " so far)";
      break;
    case MissionReason::kObjectDropped:
      s += ": the held object";
      if (ms.held_object >= 0 && ms.held_object < static_cast<int>(mission.world.boxes.size()))
        s += " '" + mission.world.boxes[static_cast<std::size_t>(ms.held_object)].name + "'";
      s += " was no longer attached to the gripper";
      break;
    default: break;
  }
  return s;
}

}  // namespace

int runCommand(int argc, char** argv) {
  Args args("run",
            "Run a mission file (docs/missions.md) in simulation: the mission state machine sequences the\n"
            "phases and drives the locomotion core, the object planner and the pose optimisation; the arm\n"
            "runs over CAN. Writes DIR/summary.json (mission, success, phases), DIR/timeseries.csv,\n"
            "DIR/can.log, DIR/view.json and DIR/run.lmlog (the run log: `locoman replay DIR/run.lmlog`).\nExit code 0 success, 1 mission failed, 2 bad input.",
            {
                {"controller", "NAME",
                 "locomanip | baseline | fixed_force (default: locomanip when the mission has an object or a door)", ""},
                {"arm-bus", "BUS",
                 "sim (the simulated motor on the virtual bus) | socketcan:IFACE (the motor on that interface, a real "
                 "one or `locoman sim-motor`; the simulated arm joint follows it; implies --realtime)", "sim"},
                {"reply-wait-us", "US",
                 "socketcan: longest wait for the motor's reply after each send; above 1000 a slow host stretches "
                 "cycles instead of missing replies", "900"},
                {"realtime", "", "pace the loop at 1 kHz on the monotonic clock", ""},
                {"sensors", "NAME",
                 "the simulator's sensor profile: config/sensors/NAME.yaml or a path (default: the mission's "
                 "sensors.profile, realistic); --set sensors.KEY=VALUE overrides it, --set sensors.seed=N its seed", ""},
                {"set", "PATH=VALUE",
                 "override a mission value (phases.2.lift_time_s=0.5, world.boxes.0.mass_kg=8) or a config value "
                 "(robot.*, locomotion.*, mpc.*, pose.*, planner.*, mission_controller.*, sensors.*, estimation.*); repeatable", "",
                 OptionKind::kRepeatedText},
                {"planner", "FILE", "object planner configuration", "config/controller/planner.yaml"},
                {"pose", "FILE", "pose optimisation configuration", "config/controller/pose.yaml"},
                {"mission-controller", "FILE", "mission controller configuration",
                 "config/controller/mission_controller.yaml"},
                {"max-seconds", "S", "simulated-time limit (0: the sum of the phase timeouts)", "0", OptionKind::kDurationOrZero},
                {"out", "DIR", "output directory", "out/run", OptionKind::kOutputDir},
            });
  args.expectPositional("MISSION.yaml", "the mission file");
  try {
    if (!args.parse(argc, argv)) return 0;
  } catch (const Error& e) {
    std::cerr << "locoman run: error: " << e.what() << "\n";
    return kExitBadInput;
  }
  const std::string out_dir = args.get("out");
  const std::string mission_path = args.positional();
  // What the controller is built from (replay/controller_setup.hpp): `replay` rebuilds the same from the log header.
  replay::ControllerSetup setup;
  sim::ScenarioDescription d;
  double max_seconds = 0.0;
  bool max_seconds_default = false;  // --max-seconds 0: the stand-up and the phase timeouts summed
  std::string arm_iface;  // empty: the simulated motor on the virtual bus
  long reply_wait_us = 0;
  // The run log's header: every text the controller is built from, after the
  // --set overrides, so `replay` rebuilds it without the disk (kind "mission").
  replay::LogHeader header;
  SensorSelection sensors;
  try {
    replay::MissionSetupFiles files;
    files.mission = mission_path;
    files.planner = args.get("planner");
    files.pose = args.get("pose");
    files.mission_controller = args.get("mission-controller");
    files.estimation = d.estimation_file;
    files.variant = args.get("controller");
    files.overrides = parseConfigOverrides(args.getAll("set"));
    setup = replay::missionSetupFromFiles(files);
    const Mission& mission = setup.mission;
    const std::string bus = args.get("arm-bus");
    const std::string prefix = "socketcan:";
    if (bus.compare(0, prefix.size(), prefix) == 0 && bus.size() > prefix.size())
      arm_iface = bus.substr(prefix.size());
    else if (bus != "sim")
      throw Error("--arm-bus '" + bus + "': expected sim or socketcan:IFACE (e.g. socketcan:vcan0)");
    if (!arm_iface.empty() && (mission.faults.arm_controller_set || mission.faults.arm_motor_set))
      throw Error(mission_path + ": faults.arm_bus: injected on the simulated bus only, not with --arm-bus " + bus);
    reply_wait_us = args.getInt("reply-wait-us");
    if (reply_wait_us < 0 || reply_wait_us > 50000) throw Error("--reply-wait-us must be in [0, 50000]");
    header.build_id = replay::buildId();
    header.command_line = commandLine("run", argc, argv);
    setup.writeTo(header);
    sensors = selectSensors(args.get("sensors").empty() ? mission.sensors.profile : args.get("sensors"),
                            setup.overrides, mission.sensors.seed);
    recordSensors(header, sensors);
    d.sensors = sensors.sensors;
    d.estimation_overrides = overridesUnder(setup.overrides, "estimation");
    d.files.robot = mission.configs.robot;
    d.files.robot_overrides = overridesUnder(overridesNotUnder(setup.overrides, kOwnConfigKeys), "robot");
    d.files.arm_driver = mission.configs.arm_driver;
    d.files.motor_dir = mission.configs.motor_dir;
    d.world = mission.world;
    d.locomotion = setup.locomotion;
    d.mpc = setup.mpc;
    d.stand_file = mission.configs.stand;
    d.controller = sim::ScenarioController::kCustom;
    d.start = sim::ScenarioStart::kNominalStance;
    d.start_x_m = mission.world.robot_start.position_m.x();
    d.start_y_m = mission.world.robot_start.position_m.y();
    d.start_yaw_rad = mission.world.robot_start.yaw_rad;
    // The validated duration of every command (args.hpp): [one tick, kMaxRunSeconds], or 0 for the default.
    const Duration max_run = args.getDuration("max-seconds");
    max_seconds = max_run.seconds;
    max_seconds_default = max_run.zero;
    if (max_run.zero) {
      // Every phase to its timeout, then the whole post-mission hold; the stand-up time as a margin.
      const LocomotionConfig& loco = setup.locomotion;
      max_seconds = static_cast<double>(loco.start.stand_up_ticks + loco.start.balance_ticks) * loco.tick_s +
                    setup.mission_controller.post_mission_hold_s;
      for (const ::locoman::Phase& p : mission.phases) max_seconds += p.timeout_s;
      max_seconds = std::min(max_seconds, kMaxRunSeconds);
    }
  } catch (const Error& e) {
    std::cerr << "locoman run: error: " << e.what() << "\n";
    return kExitBadInput;
  }
  const Mission& mission = setup.mission;
  const MissionVariant variant = setup.variant;
  const MissionControllerConfig& mc_cfg = setup.mission_controller;

  // --arm-bus socketcan:IFACE: the motor on that bus, the simulated joint follows it (hil/socketcan_arm_plant.hpp).
  std::unique_ptr<SocketCanBus> arm_bus;
  std::unique_ptr<hil::SocketCanArmPlant> arm_plant;
  if (!arm_iface.empty()) {
    try {
      const ActuatorConfig act = loadRobotConfig(mission.configs.robot, d.files.robot_overrides).arm.actuator;
      SocketCanOptions so;
      so.interface = arm_iface;
      so.filters.push_back(CanIdFilter::exact(static_cast<std::uint32_t>(act.master_id)));
      arm_bus = std::make_unique<SocketCanBus>(so);
      hil::SocketCanArmPlantOptions po;
      po.backend.reply_id = static_cast<std::uint32_t>(act.master_id);
      po.backend.reply_wait_ns = reply_wait_us * 1000;
      po.start_q_rad = d.locomotion->start.com_arm_q_rad;
      arm_plant = std::make_unique<hil::SocketCanArmPlant>(*arm_bus, act, po);
    } catch (const Error& e) {
      std::cerr << "locoman run: error: --arm-bus " << args.get("arm-bus") << ": " << e.what() << "\n";
      return kExitBadInput;
    }
    d.external_arm = arm_plant.get();
  }
  d.seconds = max_seconds;
  // Ctrl-C / SIGTERM is an operator abort, an input of the cycle: the mission
  // goes to its safe stop, the arm motor is disabled, the outputs say aborted.
  installStopSignals();
  MissionController* built = nullptr;  // the controller the scenario builds (it owns it)
  // The controller from the setup, as `replay` builds it (the scenario's configs are the setup's).
  d.make_controller = [&](const RobotModel& model, const LocomotionConfig&, const MpcConfig&,
                          const ArmDriverConfig*) -> std::unique_ptr<CoreController> {
    std::unique_ptr<MissionController> c = replay::makeMissionController(setup, model);
    built = c.get();
    return c;
  };
  sim::Scenario s(d);  // loads and validates the robot, arm driver and motor files; builds the controller
  if (!built) throw Error("locoman run: the scenario built no mission controller");
  // The mission's arm-bus faults (docs/missions.md `faults:`), in cycle ticks, on the simulated bus.
  if (!arm_plant && mission.faults.arm_controller_set)
    s.plant().arm().setCycleFaults(sim::CanArmPlant::kControllerEndpoint, mission.faults.arm_controller);
  if (!arm_plant && mission.faults.arm_motor_set)
    s.plant().arm().setCycleFaults(sim::CanArmPlant::kMotorEndpoint, mission.faults.arm_motor);
  MissionController& mc = *built;
  // The one output writer (runtime/output_dir.hpp), opened only now that every input is read and
  // validated (bad input leaves --out as it was): the folder locked, stale outputs removed,
  // partial files renamed at the end, or summary.json marked failed. None of its files may be
  // one of the inputs.
  std::unique_ptr<OutputDir> out;
  try {
    std::vector<std::string> inputs = {mission_path,
                                       mission.configs.robot,
                                       mission.configs.locomotion,
                                       mission.configs.mpc,
                                       mission.configs.stand,
                                       mission.configs.arm_driver,
                                       motorModelPath(mission.configs.motor_dir, s.model().config().arm.actuator.model),
                                       args.get("planner"),
                                       args.get("pose"),
                                       args.get("mission-controller"),
                                       sensors.path,
                                       d.estimation_file};
    for (const MissionSourceText& t : mission.sources) inputs.push_back(t.path);
    out = std::make_unique<OutputDir>(out_dir, simulationOutputs(), inputs);
  } catch (const Error& e) {
    std::cerr << "locoman run: error: --out '" << out_dir << "': " << e.what() << "\n";
    return kExitBadInput;
  }
  if (arm_plant)
    arm_plant->backend().logCanTraffic(out->partialPath("can.log"));
  else
    s.plant().logCanTraffic(out->partialPath("can.log"));

  // --max-seconds reached while the mission still runs: the cut ends like an operator abort (the
  // stop command in the cycle input, as Ctrl-C), and the run steps on until the arm driver has
  // disabled the motor (its damped hold of abort_arm_disable_s, then the disable sequence, repeated
  // up to exit_attempts times when unanswered; a margin for the abort to take effect), so a cut run
  // never leaves the motor in motor mode. Bounded: these ticks at most past the limit.
  const ArmDriver* const cut_arm = mc.armDriver();
  const double tick_s = s.locomotionConfig().tick_s;
  const auto margin_ticks = static_cast<std::uint64_t>(std::llround(kArmDisableMarginS / tick_s));
  const std::uint64_t cut_tail_ticks =
      cut_arm ? static_cast<std::uint64_t>(std::max(0, mc_cfg.abort_arm_disable_ticks)) +
                    3 * static_cast<std::uint64_t>(cut_arm->config().exit_attempts) + margin_ticks
              : 0;
  const std::uint64_t max_ticks = s.ticks() + cut_tail_ticks;

  RunReport report(mission.name, 10, tick_s);
  report.reserve(max_ticks);
  MissionMetrics metrics(mc, mission, 0.0);
  TransitionPrinter printer(mc, mission, tick_s, isatty(1) != 0);
  sim::ViewRecorder view(s.world(), {mission.name, sim::kViewSampleEveryTicks, tick_s, mc.phaseNames()});
  view.setPlan(&mc.lastMpcInput(), &mc.lastPlan(), s.mpcConfig().horizon, s.mpcConfig().dt_s);
  view.reserve(max_ticks);
  s.loop().addObserver(&report);
  s.loop().addObserver(&metrics);
  s.loop().addObserver(&printer);
  s.loop().addObserver(&view);
  // The simulated motor's model: the plant's, not the controller's (information for the reader).
  header.addFile("motor", motorModelPath(mission.configs.motor_dir, s.model().config().arm.actuator.model));
  replay::RunLogOptions log_options;
  log_options.expected_cycles = max_ticks;
  replay::RunLogWriter run_log(out->partialPath("run.lmlog"), header, log_options, &mc);
  s.loop().addObserver(&run_log);

  std::cout << "mission " << mission.name << " (" << mission_path << "), controller " << missionVariantName(variant)
            << ", " << mission.phases.size() << " phases\n";
  const bool realtime = args.flag("realtime") || arm_plant != nullptr;
  // After the mission ends (success or safe stop) the run holds this long, judged
  // as the mission (MissionMetrics::PostMission), then stops.
  MissionRunEnd::Limits limits;
  limits.mission_ticks = s.ticks();
  limits.hold_ticks = static_cast<std::uint64_t>(mc_cfg.postMissionHoldTicks());
  // The mission controller disables the arm motor at the end of its final hold (after success: the
  // post-mission hold; after a failure or abort: abort_arm_disable_s): the run waits for the driver's
  // disable sequence (a few ticks more; bounded) so it never ends in motor mode.
  limits.arm_wait_ticks =
      std::max<std::uint64_t>(limits.hold_ticks, static_cast<std::uint64_t>(mc_cfg.abort_arm_disable_ticks)) +
      margin_ticks;
  const auto requestStop = [&s] {  // the operator abort Ctrl-C gives
    OperatorCommand c = s.plant().backend().operatorCommand();
    c.stop = true;
    s.plant().backend().setOperatorCommand(c);
  };
  MissionRunEnd end(mc, limits, stopFlag(), requestStop, max_ticks);
  LoopOptions& loop = s.loop().options();
  loop.max_ticks = max_ticks;
  loop.pacing = realtime ? Pacing::kRealTime : Pacing::kAsFastAsPossible;
  loop.period_ns = static_cast<std::int64_t>(std::llround(tick_s * 1e9));
  loop.condition = &end;
  loop.time_cycles = true;
  const LoopStats stats = s.loop().run();
  const std::uint64_t ticks = stats.ticks, overruns = stats.overruns;
  const bool stop_requested = end.stopRequested(), cut = end.cut();
  const std::uint64_t cut_ticks = end.cutTicks(), end_tick = end.endTick();
  const MissionState& cut_state = end.cutState();
  const std::vector<std::int64_t>& tick_ns = end.tickNs();
  const std::vector<std::int64_t>& tick_cpu_ns = end.tickCpuNs();
  printer.done();
  const bool aborted = stop_requested;
  if (!run_log.close(aborted ? replay::EndReason::kStopped : replay::EndReason::kCompleted))
    throw RunFailure(run_log.error());
  // A cut run is reported as it was at the limit (the phase then active interrupted), not by the abort after it.
  const MissionState& ms = cut ? cut_state : mc.missionState();
  const MissionMetrics::PostMission& pm = metrics.postMission();
  // The whole run is judged: a mission that succeeded and then fell in the hold failed.
  const bool fell_after = ms.status == MissionStatus::kSucceeded && !aborted && pm.fell;
  const bool success = ms.status == MissionStatus::kSucceeded && !aborted && !fell_after;
  // How the run ended (summary.json "status" and "reason"): a signal, the
  // --max-seconds limit with the mission still running, or the mission's end.
  // (cut: set in the loop, when the limit was reached; the arm was then disabled as after an abort.)
  const std::string at = " at t=" + fmt(static_cast<double>(ticks) * tick_s, "%.3f") + " s";
  std::string status = missionStatusName(ms.status), reason;
  if (aborted) {
    // When the abort took effect (the safe stop then runs on for the post-mission hold).
    const MissionMetrics::EndDetail& e = metrics.end();
    const bool seen = e.seen && e.event.kind == MissionEventKind::kPhaseAborted;
    status = "aborted";
    reason = "stopped by signal " + stopSignalName() +
             (seen ? " at t=" + fmt(static_cast<double>(e.event.tick) * tick_s, "%.3f") + " s" : at) + " (" +
             phaseLabel(mission, seen ? e.event.phase : ms.phase) + " was active)";
  } else if (cut) {
    status = "max_seconds_reached";
    reason = "max_seconds_reached: the " +
             std::string(max_seconds_default ? "time limit (--max-seconds 0: the stand-up and the phase timeouts summed)"
                                             : "--max-seconds limit") +
             " of " + fmt(max_seconds) + " s was reached while " + phaseLabel(mission, ms.phase) + " was still running";
    if (ticks > cut_ticks) {
      const ArmDriver* arm = mc.armDriver();
      const bool arm_off = !arm || arm->state() == ArmState::kDisabled;
      reason += "; then stopped as an operator abort: " +
                std::string(arm_off ? "the arm motor disabled" : "the arm motor NOT disabled (bounded wait ended)") +
                " at t=" + fmt(static_cast<double>(ticks) * tick_s, "%.3f") + " s";
    }
  } else if (fell_after) {
    status = "fell_after_mission";
    reason = fellAfterMissionReason(mission, pm, tick_s, mc_cfg.post_mission_hold_s);
  } else if (!success) {
    reason = failureReason(mission, ms, metrics, tick_s);
  }

  report.setOk(success);
  report.setStatus(status, reason);
  report.setTicks(ticks);
  report.setStateHash(s.plant().stateHash());
  report.setNote("mission", mission.name);
  report.setNote("mission_file", mission_path);
  report.setNote("controller", missionVariantName(variant));
  report.setNote("status", status);
  report.setNote("base_state", "the controller's estimate; metrics from the simulator's truth record");
  report.setNote("objects", "the controller's tracked observations; metrics from the simulator's truth record");
  report.setJson("estimation", s.estimationMetrics().json(tick_s));
  if (ms.stop_reason != MissionReason::kNone) report.setNote("failure_reason", missionReasonName(ms.stop_reason));
  if (fell_after) report.setNote("failure_reason", "fell_after_mission");
  report.setJson("mission", jsonString(mission.name));
  report.setJson("success", success ? "true" : "false");
  report.setJson("aborted", aborted ? "true" : "false");
  report.setJson("phases", phasesJson(mission, ms, metrics, cut ? cut_ticks : ticks, cut ? "max_seconds_reached" : ""));
  {
    // The post-mission hold: configured and run (--max-seconds may cut it), its own errors, the first breach.
    std::ostringstream h;
    h << "{\"configured_s\": " << jsonNumber(mc_cfg.post_mission_hold_s) << ", \"start_tick\": "
      << (pm.started ? std::to_string(pm.start_tick) : "null") << ", \"ticks\": " << pm.ticks
      << ", \"held_s\": " << jsonNumber(static_cast<double>(pm.ticks) * tick_s)
      << ", \"max_height_error_m\": " << jsonNumber(pm.referenced_ticks ? pm.max_height_error_m : NAN)
      << ", \"max_pitch_error_rad\": " << jsonNumber(pm.referenced_ticks ? pm.max_pitch_error_rad : NAN)
      << ", \"fell\": " << (pm.fell ? "true" : "false") << ", \"fall_tick\": "
      << (pm.fell ? std::to_string(pm.fall_tick) : "null")
      << ", \"fall_reason\": " << (pm.fell ? jsonString(missionReasonName(pm.fall_reason)) : "null") << "}";
    report.setJson("post_mission", h.str());
  }
  report.setMetric("max_com_height_error_m", metrics.maxHeightError());
  report.setMetric("max_pitch_error_rad", metrics.maxPitchError());
  report.setMetric("min_com_height_ref_m", metrics.minRefHeight());
  report.setMetric("max_abs_pitch_ref_rad", metrics.maxAbsRefPitch());
  // The ticks the whole-run errors above cover (every tick with a reference, the post-mission hold's too).
  report.setMetric("measured_ticks", static_cast<double>(metrics.referencedTicks()));
  if (!mission.world.boxes.empty()) {
    // From the object's height at the grasp; null if it was never grasped.
    report.setMetric("object_max_rise_m", metrics.object(0).rise());
    report.setMetric("object_carry_distance_m", metrics.object(0).carry());
  }
  if (mission.world.door.enabled) {
    report.setMetric("door_max_angle_rad", metrics.doorMaxAngle());
    report.setMetric("door_frame_contact_ticks", static_cast<double>(metrics.doorContacts()));
  }
  report.setMetric("time_to_complete_s", success ? static_cast<double>(end_tick) * tick_s : NAN);
  const CycleOutput& last = s.loop().lastOutput();
  report.setMetric("planning_cycles_published", last.diag.mission.planning_published);
  report.setMetric("planning_cycles_late", last.diag.mission.planning_late);
  report.setMetric("planner_failures", last.diag.mission.planner_failures);
  report.setMetric("pose_failures", last.diag.mission.pose_failures);
  report.setMetric("planning_max_slices", mc.pipeline().diagnostics().max_slices);
  report.setMetric("mpc_failures", last.diag.mpc.failures);
  report.setMetric("arm_fault_flags", last.diag.arm.fault_flags);
  report.setMetric("arm_replies_missed", last.diag.arm.replies_missed);
  if (const ArmDriver* arm = mc.armDriver()) {  // the last disable sequence (zero command, exit motor mode)
    report.setJson("arm_exit_acknowledged",
                   arm->exitFrames() == 0 ? "null" : (arm->exitAcknowledged() ? "true" : "false"));
    report.setMetric("arm_exit_frames", arm->exitFrames());
  }
  report.setMetric("tick_compute_p50_us", percentile(tick_ns, 0.5) * 1e-3);
  report.setMetric("tick_compute_p99_us", percentile(tick_ns, 0.99) * 1e-3);
  report.setMetric("tick_compute_max_us", tick_ns.empty() ? NAN : *std::max_element(tick_ns.begin(), tick_ns.end()) * 1e-3);
  report.setMetric("tick_cpu_p50_us", percentile(tick_cpu_ns, 0.5) * 1e-3);
  report.setMetric("tick_cpu_p99_us", percentile(tick_cpu_ns, 0.99) * 1e-3);
  report.setMetric("tick_cpu_max_us", tick_cpu_ns.empty() ? NAN : *std::max_element(tick_cpu_ns.begin(), tick_cpu_ns.end()) * 1e-3);
  report.setNote("tick_compute", "controller + simulated plant + observers per tick, outside the controller: "
                                 "tick_compute_* on the monotonic clock (includes preemption by other processes), "
                                 "tick_cpu_* in the thread's CPU time");
  if (realtime) report.setMetric("realtime_overruns", static_cast<double>(overruns));
  out->write("view.json", view.json());
  s.plant().closeCanLog();
  if (arm_plant) {
    const hil::SocketCanArmBackendStats& bs = arm_plant->backend().stats();
    report.setNote("arm_bus", "socketcan:" + arm_iface);
    report.setMetric("arm_bus_frames_sent", static_cast<double>(bs.frames_sent));
    report.setMetric("arm_bus_frames_received", static_cast<double>(bs.frames_received));
    report.setMetric("arm_bus_send_failures", static_cast<double>(bs.send_failures));
    report.setMetric("arm_bus_reply_timeouts", static_cast<double>(bs.reply_timeouts));
    report.setMetric("arm_bus_rx_overflow", static_cast<double>(bs.rx_overflow + arm_plant->rxOverflow()));
    report.setMetric("arm_motor_replies_decoded", static_cast<double>(arm_plant->repliesDecoded()));
    arm_plant->backend().flushLog();  // a can.log that cannot be written fails the run (RunFailure, exit 1)
  } else {
    report.setNote("arm_bus", "sim");
  }
  report.write(*out);

  std::cout << "mission " << mission.name << ": "
            << (success ? "succeeded" : aborted ? "ABORTED" : cut ? "STOPPED at --max-seconds"
                                                    : fell_after ? "FAILED (fell after the mission)" : "FAILED")
            << " after "
            << fmt(static_cast<double>(cut ? cut_ticks : ticks) * tick_s, "%.2f") << " s";
  if (!mission.world.boxes.empty()) {
    if (metrics.object(0).grasped)
      std::cout << ", object lifted " << fmt(metrics.object(0).rise(), "%.3f") << " m (above its height at the grasp), carried "
                << fmt(metrics.object(0).carry(), "%.2f") << " m";
    else
      std::cout << ", object never grasped";
  }
  if (std::isfinite(metrics.maxHeightError()))
    std::cout << ", max CoM height error " << fmt(metrics.maxHeightError(), "%.4f") << " m, max pitch error "
              << fmt(metrics.maxPitchError(), "%.4f") << " rad";
  else
    std::cout << ", no CoM reference tracked";
  std::cout << " -> " << out_dir << "\n";
  if (!reason.empty()) std::cout << "  reason: " << reason << "\n";
  return success ? 0 : kExitFailed;
}

}  // namespace locoman::cli
