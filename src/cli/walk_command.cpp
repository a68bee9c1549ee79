// locoman walk: the walking controller (baseline convex MPC) in simulation.

#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "args.hpp"
#include "commands.hpp"
#include "locoman/core/error.hpp"
#include "locoman/locomotion/locomotion_config.hpp"
#include "locoman/runtime/cycle_loop.hpp"
#include "locoman/runtime/run_metrics.hpp"
#include "locoman/runtime/output_dir.hpp"
#include "locoman/runtime/run_report.hpp"
#include "locoman/arm/arm_driver.hpp"
#include "locoman/arm/motor_model.hpp"
#include "locoman/replay/run_log_writer.hpp"
#include "run_log_support.hpp"
#include "sensor_selection.hpp"
#include "sim/scenario.hpp"
#include "sim/view_recorder.hpp"

namespace locoman::cli {
namespace {

// Applies a lateral push at a given tick (outside the controller, on the world).
class PushObserver : public CycleObserver {
 public:
  PushObserver(sim::World& world, std::uint64_t at_tick, int steps, double force_n)
      : world_(world), at_tick_(at_tick), steps_(steps), force_n_(force_n) {}
  void onCycle(const CycleInput& in, const SimTruth&, const CycleOutput&) override {
    if (steps_ > 0 && in.tick == at_tick_) world_.applyExternalForce(Vec3(0.0, force_n_, 0.0), steps_);
  }

 private:
  sim::World& world_;
  std::uint64_t at_tick_;
  int steps_;
  double force_n_;
};

}  // namespace

int walkCommand(int argc, char** argv) {
  Args args("walk",
            "Walk the simulated robot with the convex-MPC walking controller: stand up, balance, then the\n"
            "configured gait at the commanded velocity. The arm rides along over CAN (arm driver ->\n"
            "virtual bus -> simulated MIT motor). Writes DIR/summary.json, DIR/timeseries.csv, DIR/can.log,\n"
            "DIR/run.lmlog (the run log: `locoman replay DIR/run.lmlog`) and DIR/view.json.",
            simulationOptions({
                {"vx", "V", "forward speed command, m/s (yaw-aligned frame)", "0"},
                {"vy", "V", "lateral speed command, m/s", "0"},
                {"yaw-rate", "W", "yaw-rate command, rad/s", "0"},
                {"seconds", "S", "simulated time", "10"},
                {"controller", "NAME", "MPC variant (only 'baseline': no manipulation force)", "baseline"},
                {"gait", "NAME", "stand | trot | walk | pace (default: walking_gait of the locomotion file)", ""},
                {"locomotion", "FILE", "locomotion configuration", "config/controller/locomotion.yaml"},
                {"mpc", "FILE", "MPC configuration", "config/controller/mpc.yaml"},
                {"push-n", "N", "lateral push force (world +y), N; 0 = no push", "0"},
                {"push-at-s", "T", "push start time, s", "5"},
                {"push-duration-s", "D", "push duration, s", "0.1"},
                {"start", "POSE", "stand (nominal stance) | crouch (the stand scenario's crouch; the controller stands up)", "stand"},
                {"stand-config", "FILE", "crouch pose for --start crouch", "config/controller/stand.yaml"},
                {"arm-driver", "FILE", "arm driver configuration", "config/arm/driver.yaml"},
                {"motor-dir", "DIR", "simulated motor models (the robot file names the model)", "config/arm/motors"},
            }));
  if (!args.parse(argc, argv)) return 0;

  const Duration duration = args.getDuration("seconds");
  const double seconds = duration.seconds;
  const std::string controller = args.get("controller");
  if (controller != "baseline")
    throw Error("--controller '" + controller + "' is not available here (only 'baseline')");
  OperatorCommand command;
  command.vx_mps = args.getDouble("vx");
  command.vy_mps = args.getDouble("vy");
  command.yaw_rate_radps = args.getDouble("yaw-rate");
  for (double v : {command.vx_mps, command.vy_mps, command.yaw_rate_radps})
    if (!std::isfinite(v)) throw Error("velocity commands must be finite numbers");
  const double push_n = args.getDouble("push-n", -2000.0, 2000.0);
  const double push_at_s = push_n != 0.0 ? args.getDouble("push-at-s", 0.0, seconds, "within --seconds") : 0.0;
  const double push_duration_s = push_n != 0.0 ? args.getDouble("push-duration-s", kTickSeconds, 10.0) : 0.0;
  if (push_n != 0.0 && push_at_s + push_duration_s > seconds)
    throw Error("the push (--push-at-s " + args.get("push-at-s") + " + --push-duration-s " + args.get("push-duration-s") +
                ") ends after the run (--seconds " + args.get("seconds") + ")");

  const std::string start = args.get("start");
  if (start != "stand" && start != "crouch") throw Error("--start must be 'stand' or 'crouch', got '" + start + "'");
  sim::ScenarioDescription d;
  d.files.robot = args.get("robot");
  d.files.world = args.get("world");
  d.files.arm_driver = args.get("arm-driver");
  d.files.motor_dir = args.get("motor-dir");
  d.locomotion_file = args.get("locomotion");
  if (!args.get("gait").empty()) d.walking_gait = gaitFromName(args.get("gait"));
  {
    LocomotionConfig loco = loadLocomotionConfig(d.locomotion_file);
    // The one command range (locomotion_config.hpp; a mission's walk phase has the same): the controller
    // would clamp beyond it, and the stand gait takes no velocity: reject instead of silently using less.
    const GaitType gait = d.walking_gait ? *d.walking_gait : loco.walking_gait;
    const char* const names[3] = {"vx", "vy", "yaw-rate"};
    for (int i = 0; i < 3; ++i) {
      const VelocityCommandLimit lim = velocityCommandLimit(loco, gait, i, d.locomotion_file);
      args.getDouble(names[i], lim.max > 0.0 ? -lim.max : 0.0, lim.max, lim.why);
    }
    d.locomotion = loco;
  }
  d.mpc_file = args.get("mpc");
  d.stand_file = args.get("stand-config");
  d.controller = sim::ScenarioController::kWalk;
  const std::vector<ConfigOverride> overrides = parseConfigOverrides(args.getAll("set"));
  for (const ConfigOverride& x : overrides)
    if (x.path.rfind("sensors.", 0) != 0 && x.path.rfind("estimation.", 0) != 0)
      throw Error(x.text() + ": walk takes only sensors.* and estimation.* overrides");
  d.estimation_overrides = overridesUnder(overrides, "estimation");
  const SensorSelection sensors = selectSensors(args.get("sensors"), overrides, 1);
  d.sensors = sensors.sensors;
  // Start in the nominal stance (or the crouch), feet just touching the ground.
  d.start = start == "crouch" ? sim::ScenarioStart::kCrouch : sim::ScenarioStart::kNominalStance;
  d.command = command;
  d.seconds = seconds;
  const std::string out_dir = args.get("out");
  installStopSignals();
  d.stop_flag = stopFlag();
  sim::Scenario scenario(d);  // loads and validates every input file
  // The output folder (runtime/output_dir.hpp) only now, after every input was read; none of
  // its files may be one of them.
  std::vector<std::string> inputs = {d.files.robot, d.files.world, d.files.arm_driver, d.locomotion_file, d.mpc_file,
                                     motorModelPath(d.files.motor_dir, scenario.model().config().arm.actuator.model)};
  if (start == "crouch") inputs.push_back(d.stand_file);
  inputs.push_back(sensors.path);
  inputs.push_back(d.estimation_file);
  OutputDir out(out_dir, simulationOutputs(), inputs);
  scenario.plant().logCanTraffic(out.partialPath("can.log"));
  // The run log's header holds the texts `replay` rebuilds the controller from
  // (replay --verify checks they give this run's outputs).
  replay::LogHeader header;
  header.build_id = replay::buildId();
  header.command_line = commandLine("walk", argc, argv);
  header.controller = "walk";
  header.addFile("robot", d.files.robot);
  header.addFile("world", d.files.world);
  header.addFile("arm_driver", d.files.arm_driver);
  header.addFile("locomotion", d.locomotion_file);
  header.addFile("mpc", d.mpc_file);
  if (start == "crouch") header.addFile("stand", d.stand_file);
  if (!args.get("gait").empty()) header.setParam("gait", args.get("gait"));
  recordSensors(header, sensors);
  recordEstimation(header, d.estimation_file, d.estimation_overrides, d.start_x_m, d.start_y_m);
  WalkController& walk = *scenario.walkController();
  const MpcConfig& mpc = scenario.mpcConfig();
  const LocomotionConfig& loco = scenario.locomotionConfig();
  sim::World& world = scenario.world();
  CycleLoop& loop = scenario.loop();
  const RunMetrics& metrics = scenario.metrics();
  const std::uint64_t ticks = scenario.ticks();
  RunReport report("walk", 10, loco.tick_s);
  report.reserve(ticks);
  // Metrics from one second after the gait starts (after the command ramp).
  const std::uint64_t from_tick = metrics.fromTick();
  report.setMetricsWindow(from_tick);
  PushObserver push(world, static_cast<std::uint64_t>(std::llround(push_at_s / loco.tick_s)),
                    push_n != 0.0 ? static_cast<int>(std::llround(push_duration_s / loco.tick_s)) : 0, push_n);
  loop.addObserver(&report);
  loop.addObserver(&push);
  sim::ViewRecorder view(world, {"walk", sim::kViewSampleEveryTicks, loco.tick_s, {"stand_up", "balance", "walking", "hold_no_estimate"}});
  view.setPlan(&walk.lastMpcInput(), &walk.lastPlan(), mpc.horizon, mpc.dt_s);
  view.setTrunkHeightReference(loco.start.default_height_m);
  view.reserve(ticks);
  loop.addObserver(&view);
  replay::RunLogOptions log_options;
  log_options.expected_cycles = ticks;
  replay::RunLogWriter run_log(out.partialPath("run.lmlog"), header, log_options,
                              dynamic_cast<SnapshotableController*>(&scenario.controller()));
  loop.addObserver(&run_log);

  const LoopStats stats = loop.run();
  if (!run_log.close(loop.stopped() ? replay::EndReason::kStopped : replay::EndReason::kCompleted))
    throw RunFailure(run_log.error());
  const std::uint32_t arm_faults = loop.lastOutput().diag.arm.fault_flags;
  const bool arm_ok = arm_faults == 0;
  const bool stopped = loop.stopped();
  const bool ok = !stopped && !metrics.fell() && stats.ticks == ticks && arm_ok;
  report.setOk(ok);
  report.setTicks(stats.ticks);
  // Why the run did not succeed, most decisive first: a stop signal ends the
  // run whatever the robot did (it did not fall because of it).
  std::string status = "succeeded", reason;
  char when[128];
  std::snprintf(when, sizeof when, " at t=%.3f s (after %llu of %llu ticks)",
                static_cast<double>(stats.ticks) * loco.tick_s, static_cast<unsigned long long>(stats.ticks),
                static_cast<unsigned long long>(ticks));
  if (stopped) {
    status = "stopped";
    reason = "stopped by signal " + stopSignalName() + when;
  } else if (metrics.fell()) {
    status = "failed";
    reason = metrics.fallReason(loco.tick_s);
  } else if (!arm_ok) {
    status = "failed";
    reason = "arm fault: flags " + armFaultNames(arm_faults) + ", arm state " +
             to_string(static_cast<ArmState>(loop.lastOutput().diag.arm.state)) + ", " +
             std::to_string(loop.lastOutput().diag.arm.replies_missed) + " CAN replies missed";
  } else if (stats.ticks != ticks) {
    status = "failed";
    reason = std::string("the run ended early") + when;
  }
  report.setStatus(status, reason);
  report.setStateHash(scenario.plant().stateHash());  // world + arm motor + virtual bus
  report.setNote("controller", controller);
  report.setNote("gait", gaitName(loco.walking_gait));
  report.setNote("base_state", "the controller's estimate; metrics from the simulator's truth record");
  report.setJson("estimation", scenario.estimationMetrics().json(loco.tick_s));
  report.setMetric("command_vx_mps", command.vx_mps);
  report.setMetric("command_vy_mps", command.vy_mps);
  report.setMetric("command_yaw_rate_radps", command.yaw_rate_radps);
  report.setMetric("mean_forward_speed_mps", metrics.meanForwardSpeed());
  report.setMetric("mean_lateral_speed_mps", metrics.meanLateralSpeed());
  report.setMetric("mean_yaw_rate_radps", metrics.meanYawRate());
  report.setMetric("max_height_error_m", metrics.maxHeightError());
  report.setMetric("max_abs_roll_rad", metrics.maxAbsRoll());
  report.setMetric("max_abs_pitch_rad", metrics.maxAbsPitch());
  report.setMetric("mpc_solves", metrics.mpcSolves());
  report.setMetric("mpc_failures", metrics.mpcFailures());
  report.setMetric("torque_clamped_ticks", loop.lastOutput().diag.loco.clamped_ticks);
  report.setMetric("push_n", push_n);
  report.setMetric("arm_q_final_rad", world.sensors().arm_q_rad);
  report.setNote("start", start);
  report.setNote("arm_state", to_string(static_cast<ArmState>(loop.lastOutput().diag.arm.state)));
  report.setMetric("arm_fault_flags", loop.lastOutput().diag.arm.fault_flags);
  report.setMetric("arm_replies_missed", loop.lastOutput().diag.arm.replies_missed);
  out.write("view.json", view.json());
  scenario.plant().closeCanLog();
  report.write(out);

  std::string headline = "ok";
  if (stopped)
    headline = "STOPPED (" + reason + ")";
  else if (!ok)
    headline = "FAILED (" + reason + ")";
  else if (!report.ok())
    headline = "FAILED (run shorter than the metrics window)";
  std::cout << "walk: " << headline << ", " << stats.ticks << " ticks, forward "
            << metrics.meanForwardSpeed() << " m/s, lateral " << metrics.meanLateralSpeed() << " m/s, yaw rate "
            << metrics.meanYawRate() << " rad/s, max height error " << metrics.maxHeightError() << " m, max |roll| "
            << metrics.maxAbsRoll() << ", max |pitch| " << metrics.maxAbsPitch() << ", MPC failures "
            << metrics.mpcFailures() << " / " << metrics.mpcSolves() << " -> " << out_dir << "\n";
  return report.ok() ? kExitOk : kExitRunFailed;
}

}  // namespace locoman::cli
