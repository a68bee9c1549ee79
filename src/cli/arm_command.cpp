// locoman arm: the arm bench over SocketCAN. Enable, zero, follow a joint
// trajectory, hold, disable; real-time paced; DIR/summary.json with the
// tracking error, reply counts, round-trip latency and faults.

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <vector>

#include "args.hpp"
#include "commands.hpp"
#include "hil/arm_bench_controller.hpp"
#include "hil/arm_bench_replay.hpp"
#include "locoman/replay/run_log_writer.hpp"
#include "locoman/runtime/run_report.hpp"
#include "run_log_support.hpp"
#include "hil/socketcan_arm_backend.hpp"
#include "locoman/arm/arm_driver.hpp"
#include "locoman/arm/arm_trajectory.hpp"
#include "locoman/arm/motor_model.hpp"
#include "locoman/core/error.hpp"
#include "locoman/runtime/cycle_loop.hpp"
#include "locoman/runtime/output_dir.hpp"

namespace locoman::cli {
namespace {

volatile std::sig_atomic_t g_stop = 0;
void onSignal(int) { g_stop = 1; }

/// Ends the loop once the bench controller reports done.
class FinishObserver final : public CycleObserver {
 public:
  explicit FinishObserver(hil::SocketCanArmBackend& b) : backend_(b) {}
  void onCycle(const CycleInput&, const SimTruth&, const CycleOutput& out) override {
    if (out.phase == static_cast<int>(hil::BenchPhase::kDone)) backend_.finish();
  }

 private:
  hil::SocketCanArmBackend& backend_;
};

double percentileUs(std::vector<std::int64_t> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5));
  return static_cast<double>(v[i]) * 1e-3;
}

std::string faultNames(std::uint32_t f) {
  std::string s;
  auto add = [&](std::uint32_t bit, const char* name) {
    if (f & bit) s += std::string(s.empty() ? "" : ", ") + jsonString(name);
  };
  add(kArmFaultCommLost, "comm_lost");
  add(kArmFaultMotorError, "motor_error");
  add(kArmFaultBusOff, "bus_off");
  return "[" + s + "]";
}

}  // namespace

int armCommand(int argc, char** argv) {
  Args args("arm",
            "Arm bench over SocketCAN: enable, zero, follow a joint trajectory, hold, disable (real time, 1 kHz).\n"
            "Works against a real motor (can0) or `locoman sim-motor` (vcan0). Writes DIR/summary.json and\n"
            "DIR/run.lmlog (the frames that arrived each cycle are logged inputs: it replays bit for bit).",
            {{"can", "IFACE", "CAN interface (can0, vcan0)", ""},
             {"trajectory", "FILE", "joint trajectory", "config/arm/trajectory.yaml"},
             {"out", "DIR", "output folder", "out/arm", OptionKind::kOutputDir},
             {"model", "NAME", "motor model (config/arm/motors/<name>.yaml): ranges, ids, reply format", "AK10-9"},
             {"motors", "DIR", "motor model folder", "config/arm/motors"},
             {"driver", "FILE", "arm driver configuration", "config/arm/driver.yaml"},
             {"reply-wait-us", "US",
              "longest wait for a reply after each send; above 1000 a slow host stretches cycles instead of missing replies",
              "900"},
             {"can-log", "", "also write DIR/can.log (candump format)", ""},
             {"fail-missed-above", "N", "fail (exit 1) if more than N replies were missed (-1: off)", "-1"},
             {"fail-rms-above", "RAD", "fail (exit 1) if the tracking RMS error exceeds RAD (0: off)", "0"}});
  if (!args.parse(argc, argv)) return 0;
  if (args.get("can").empty()) throw Error("--can IFACE is required");
  const long wait_us = args.getInt("reply-wait-us");
  const long fail_missed = args.getInt("fail-missed-above");
  const double fail_rms = args.getDouble("fail-rms-above");
  if (!(fail_rms >= 0.0)) throw Error("--fail-rms-above must be >= 0");
  if (wait_us < 0 || wait_us > 50000) throw Error("--reply-wait-us must be in [0, 50000]");

  loadMotorModelByName(args.get("motors"), args.get("model"));  // a clear error for an unknown model
  // The bench is built from the texts in the run log's header, exactly as `replay` rebuilds it.
  replay::LogHeader header;
  header.build_id = replay::buildId();
  header.command_line = commandLine("arm", argc, argv);
  header.controller = "arm-bench";
  header.addFile("motor", motorModelPath(args.get("motors"), args.get("model")));
  header.addFile("arm_driver", args.get("driver"));
  header.addFile("trajectory", args.get("trajectory"));
  const hil::ArmBenchSetup setup = hil::armBenchSetupFromHeader(header);
  const ActuatorConfig& act = setup.motor.actuator;

  SocketCanOptions so;
  so.interface = args.get("can");
  so.filters.push_back(CanIdFilter::exact(static_cast<std::uint32_t>(act.master_id)));
  SocketCanBus bus(so);

  hil::SocketCanArmBackendOptions bo;
  bo.reply_id = static_cast<std::uint32_t>(act.master_id);
  bo.reply_wait_ns = wait_us * 1000;
  hil::SocketCanArmBackend backend(bus, bo);
  backend.setStopFlag(&g_stop);
  const std::unique_ptr<hil::ArmBenchController> bench = hil::buildArmBench(setup);
  hil::ArmBenchController& controller = *bench;

  // The output folder (runtime/output_dir.hpp) once every input is read, the bus open and the
  // bench built; none of its files may be one of the inputs.
  const std::string out_dir = args.get("out");
  OutputDir out(out_dir, {"summary.json", "can.log", "run.lmlog"},
                {motorModelPath(args.get("motors"), args.get("model")), args.get("driver"), args.get("trajectory")});
  const bool can_log = args.flag("can-log");
  if (can_log) backend.logCanTraffic(out.partialPath("can.log"));

  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  LoopOptions lo;
  lo.pacing = Pacing::kRealTime;
  lo.max_ticks = controller.maxTicks();
  CycleLoop loop(backend, controller, lo);
  FinishObserver finish(backend);
  loop.addObserver(&finish);
  replay::RunLogOptions log_options;
  log_options.expected_cycles = controller.maxTicks();
  replay::RunLogWriter run_log(out.partialPath("run.lmlog"), header, log_options, &controller);
  loop.addObserver(&run_log);
  backend.startClock();
  const LoopStats ls = loop.run();
  const bool log_ok = run_log.close(g_stop ? replay::EndReason::kStopped : replay::EndReason::kCompleted);
  if (!log_ok) std::fprintf(stderr, "arm: run log: %s\n", run_log.error().c_str());
  const double wall_s = backend.elapsedSeconds();
  backend.flushLog();

  const ArmDiagnostics& d = controller.driver().diagnostics();
  const hil::SocketCanArmBackendStats& bs = backend.stats();
  const hil::BenchMetrics& m = controller.metrics();
  const bool completed = controller.phase() == hil::BenchPhase::kDone;
  const bool ok = controller.succeeded();
  std::ostringstream j;
  j.precision(9);
  j << "{\n"
    << "  \"interface\": " << jsonString(so.interface) << ",\n"
    << "  \"motor_model\": " << jsonString(act.model) << ",\n"
    << "  \"completed\": " << (completed ? "true" : "false") << ",\n"
    << "  \"success\": " << (ok ? "true" : "false") << ",\n"
    << "  \"failure\": " << jsonString(controller.failure()) << ",\n"
    << "  \"final_phase\": " << jsonString(hil::to_string(controller.phase())) << ",\n"
    << "  \"final_state\": " << jsonString(to_string(controller.driver().state())) << ",\n"
    // The disable sequence that ended the run (zero command, exit motor mode; repeated while unanswered).
    << "  \"exit_frames\": " << controller.driver().exitFrames() << ",\n"
    << "  \"exit_acknowledged\": "
    << (controller.driver().exitFrames() == 0 ? "null" : controller.driver().exitAcknowledged() ? "true" : "false")
    << ",\n"
    << "  \"ticks\": " << ls.ticks << ",\n"
    << "  \"overruns\": " << ls.overruns << ",\n"
    << "  \"wall_time_s\": " << jsonNumber(wall_s) << ",\n"
    << "  \"effective_rate_hz\": " << jsonNumber(wall_s > 0.0 ? static_cast<double>(ls.ticks) / wall_s : 0.0) << ",\n"
    << "  \"worst_cycle_us\": " << jsonNumber(static_cast<double>(ls.worst_cycle_ns) * 1e-3) << ",\n"
    << "  \"tracking_samples\": " << m.samples << ",\n"
    << "  \"tracking_rms_rad\": " << jsonNumber(m.rms()) << ",\n"
    << "  \"tracking_max_rad\": " << jsonNumber(m.max_abs_error_rad) << ",\n"
    << "  \"frames_sent\": " << d.frames_sent << ",\n"
    << "  \"replies_received\": " << d.replies_ok << ",\n"
    << "  \"replies_missed\": " << d.replies_missed << ",\n"
    << "  \"bad_id\": " << d.bad_id << ",\n"
    << "  \"bad_length\": " << d.bad_length << ",\n"
    << "  \"foreign_frames\": " << d.foreign_frames << ",\n"
    << "  \"zeroings\": " << d.zeroings << ",\n"
    << "  \"faults\": " << faultNames(d.fault_flags) << ",\n"
    << "  \"comm_lost_events\": " << d.comm_lost_events << ",\n"
    << "  \"motor_error_events\": " << d.motor_error_events << ",\n"
    << "  \"bus_off_events\": " << d.bus_off_events << ",\n"
    << "  \"last_error_code\": " << d.last_error_code << ",\n"
    << "  \"temperature_c\": " << jsonNumber(d.temperature_c) << ",\n"
    << "  \"backend_send_failures\": " << bs.send_failures << ",\n"
    << "  \"backend_reply_timeouts\": " << bs.reply_timeouts << ",\n"
    << "  \"backend_rx_overflow\": " << bs.rx_overflow << ",\n"
    << "  \"latency_samples\": " << bs.latency_ns.size() << ",\n"
    << "  \"latency_p50_us\": " << jsonNumber(percentileUs(bs.latency_ns, 0.50)) << ",\n"
    << "  \"latency_p99_us\": " << jsonNumber(percentileUs(bs.latency_ns, 0.99)) << ",\n"
    << "  \"latency_max_us\": " << jsonNumber(percentileUs(bs.latency_ns, 1.0)) << ",\n"
    << "  \"run_log\": " << jsonString(out.finalPath("run.lmlog")) << ",\n"
    << "  \"can_log\": " << (can_log ? jsonString(out.finalPath("can.log")) : "null") << "\n"
    << "}\n";
  const std::string path = out.finalPath("summary.json");
  out.write("summary.json", j.str());
  out.commit();
  std::printf("arm: %s (%s), %llu ticks, tracking RMS %.5f rad max %.5f rad, replies %u received %u missed, "
              "latency p50 %.1f us p99 %.1f us, faults %s, motor exit %s -> %s\n",
              ok ? "ok" : "FAILED", ok ? "completed" : controller.failure(),
              static_cast<unsigned long long>(ls.ticks), m.rms(), m.max_abs_error_rad, d.replies_ok,
              d.replies_missed, percentileUs(bs.latency_ns, 0.5), percentileUs(bs.latency_ns, 0.99),
              faultNames(d.fault_flags).c_str(),
              controller.driver().exitFrames() == 0 ? "not sent"
              : controller.driver().exitAcknowledged() ? "acknowledged" : "NOT acknowledged",
              path.c_str());
  if (!ok) return kExitRunFailed;
  if (!log_ok) return kExitRunFailed;
  if (fail_missed >= 0 && d.replies_missed > static_cast<unsigned long>(fail_missed)) {
    std::printf("arm: FAILED: %u replies missed (limit %ld)\n", d.replies_missed, fail_missed);
    return kExitRunFailed;
  }
  if (fail_rms > 0.0 && !(m.rms() <= fail_rms)) {
    std::printf("arm: FAILED: tracking RMS %.5f rad above %.5f rad\n", m.rms(), fail_rms);
    return kExitRunFailed;
  }
  return kExitOk;
}

}  // namespace locoman::cli
