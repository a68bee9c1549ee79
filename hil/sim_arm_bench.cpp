#include "hil/sim_arm_bench.hpp"

#include <sstream>

#include "locoman/config/robot_config.hpp"
#include "locoman/core/error.hpp"
#include "locoman/runtime/cycle_loop.hpp"

namespace locoman::hil {

namespace {
constexpr double kTickS = 0.001;
}

SimArmBenchBackend::SimArmBenchBackend(const MotorModel& motor, const sim::ArmRigConfig& rig)
    : plant_(motor, motor.actuator, kTickS), rig_(rig) {}

bool SimArmBenchBackend::read(std::uint64_t tick, CycleInput& in) {
  in = CycleInput{};
  in.tick = tick;
  tick_ = tick;
  plant_.collectReplies(tick, in.can_rx);
  return true;
}

void SimArmBenchBackend::write(const CycleOutput& out) {
  plant_.onControllerFrames(tick_, out.can_tx);
  rig_.step(plant_.jointTorque(tick_, rig_.q(), rig_.qd()), kTickS);
}

replay::LogHeader simArmBenchHeader(const SimArmBenchOptions& o) {
  replay::LogHeader h;
  h.build_id = replay::buildId();
  h.command_line = o.command_line;
  h.controller = "arm-bench";
  h.addFile("motor", o.motor);
  h.addFile("arm_driver", o.driver);
  h.addFile("trajectory", o.trajectory);
  h.addFile("robot", o.robot);
  std::ostringstream p;
  p.precision(17);
  p << o.payload_kg;
  h.setParam("payload_kg", p.str());
  return h;
}

SimArmBenchResult runSimArmBench(const SimArmBenchOptions& o) {
  const replay::LogHeader header = simArmBenchHeader(o);
  const ArmBenchSetup setup = armBenchSetupFromHeader(header);
  const std::unique_ptr<ArmBenchController> bench = buildArmBench(setup);
  const RobotConfig robot = loadRobotConfigFromString(header.file("robot").text, o.robot);
  SimArmBenchBackend backend(setup.motor,
                             sim::armRigConfigFromRobot(robot, o.payload_kg, setup.motor.physics.rotor_inertia_kgm2));
  LoopOptions lo;
  lo.max_ticks = bench->maxTicks();
  CycleLoop loop(backend, *bench, lo);
  // Ends the loop once the bench is done (one cycle after, as the real-time bench does).
  struct Finish final : CycleObserver {
    bool done = false;
    void onCycle(const CycleInput&, const SimTruth&, const CycleOutput& out) override {
      done = out.phase == static_cast<int>(BenchPhase::kDone);
    }
  } finish;
  loop.addObserver(&finish);
  std::unique_ptr<replay::RunLogWriter> log;
  if (!o.run_log_path.empty()) {
    replay::RunLogOptions opt;
    opt.expected_cycles = bench->maxTicks();
    log = std::make_unique<replay::RunLogWriter>(o.run_log_path, header, opt, bench.get());
    loop.addObserver(log.get());
  }
  SimArmBenchResult r;
  while (r.ticks < lo.max_ticks && !finish.done && loop.stepOnce()) ++r.ticks;
  if (log && !log->close(replay::EndReason::kCompleted)) throw Error(log->error());
  r.succeeded = bench->succeeded();
  r.rms_rad = bench->metrics().rms();
  r.final_q_rad = backend.rig().q();
  return r;
}

}  // namespace locoman::hil
