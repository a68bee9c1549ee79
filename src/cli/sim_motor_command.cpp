// locoman sim-motor: the simulated MIT motor (joint + link + payload in ODE,
// real time) served on a SocketCAN interface, standing in for the real motor.

#include <csignal>
#include <cstdio>
#include <iostream>

#include "args.hpp"
#include "commands.hpp"
#include "hil/socketcan_sim_motor.hpp"
#include "locoman/arm/motor_model.hpp"
#include "locoman/config/robot_config.hpp"
#include "locoman/core/error.hpp"
#include "sim/arm_rig.hpp"
#include "sim/sim_motor.hpp"

namespace locoman::cli {
namespace {

volatile std::sig_atomic_t g_stop = 0;
void onSignal(int) { g_stop = 1; }

}  // namespace

int simMotorCommand(int argc, char** argv) {
  Args args("sim-motor",
            "Serve the simulated MIT-protocol motor on a SocketCAN interface: the arm joint, link and an optional\n"
            "payload simulated with ODE in real time. Runs until SIGINT/SIGTERM or --seconds.",
            {{"can", "IFACE", "CAN interface (can0, vcan0)", ""},
             {"model", "NAME", "motor model (config/arm/motors/<name>.yaml)", "AK10-9"},
             {"motors", "DIR", "motor model folder", "config/arm/motors"},
             {"robot", "FILE", "robot configuration (arm link geometry)", "config/robot/aliengo.yaml"},
             {"payload-kg", "M", "point mass at the link tip", "0"},
             {"initial-angle-rad", "Q", "start angle of the link (0 forward, pi/2 hanging)", "1.5707963267948966"},
             {"seconds", "S", "stop after S seconds (0: until a signal)", "0", OptionKind::kDurationOrUntilStopped}});
  if (!args.parse(argc, argv)) return 0;
  if (args.get("can").empty()) throw Error("--can IFACE is required");
  const Duration duration = args.getDuration("seconds");
  const double seconds = duration.until_stopped ? 0.0 : duration.seconds;
  const MotorModel model = loadMotorModelByName(args.get("motors"), args.get("model"));
  const RobotConfig robot = loadRobotConfig(args.get("robot"));
  sim::ArmRigConfig rc = sim::armRigConfigFromRobot(robot, args.getDouble("payload-kg"), model.physics.rotor_inertia_kgm2);
  rc.initial_q_rad = args.getDouble("initial-angle-rad");
  sim::ArmRig rig(rc);
  sim::SimMotor motor(model);

  SocketCanOptions so;
  so.interface = args.get("can");
  so.filters.push_back(CanIdFilter::exact(static_cast<std::uint32_t>(model.actuator.can_id)));
  SocketCanBus bus(so);

  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  std::cerr << "sim-motor: " << model.actuator.model << " id " << model.actuator.can_id << " replying on id "
            << model.actuator.master_id << " on " << so.interface << ", payload " << rc.payload_kg << " kg\n";
  hil::SocketCanSimMotor server(bus, motor, rig);
  hil::SimMotorServerOptions opt;
  opt.seconds = seconds;
  const hil::SimMotorServerStats st = server.run(opt, &g_stop);
  std::printf(
      "sim-motor: %.2f s, %llu steps (%llu late, %llu overruns), %llu frames received, %llu replies, "
      "%llu send failures, %llu watchdog trips, %llu commands ignored outside motor mode, q %.4f rad, "
      "motor position %.4f rad\n",
      st.elapsed_s, static_cast<unsigned long long>(st.steps), static_cast<unsigned long long>(st.late_steps),
      static_cast<unsigned long long>(st.overruns), static_cast<unsigned long long>(st.frames_received),
      static_cast<unsigned long long>(st.replies_sent), static_cast<unsigned long long>(st.send_failures),
      static_cast<unsigned long long>(st.watchdog_trips), static_cast<unsigned long long>(st.commands_ignored),
      st.final_q_rad, st.final_motor_position_rad);
  return kExitOk;
}

}  // namespace locoman::cli
