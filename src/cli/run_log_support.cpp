#include "run_log_support.hpp"

#include <utility>
#include <iostream>

#include "hil/arm_bench_replay.hpp"
#include "locoman/arm/arm_driver.hpp"
#include "locoman/replay/run_log_writer.hpp"

namespace locoman::cli {
namespace {

volatile std::sig_atomic_t g_stop = 0;  // 0, or the number of the first stop signal received
void onStopSignal(int sig) {
  if (g_stop == 0) g_stop = sig;
}

}  // namespace

const replay::ControllerRegistry& controllerRegistry() {
  static const replay::ControllerRegistry r = [] {
    replay::ControllerRegistry x;
    replay::addRuntimeControllers(x);
    hil::addArmBenchController(x);
    return x;
  }();
  return r;
}

void installStopSignals() {
  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

const volatile std::sig_atomic_t* stopFlag() { return &g_stop; }

std::string stopSignalName() {
  switch (g_stop) {
    case 0: return "";
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    default: return "signal " + std::to_string(static_cast<int>(g_stop));
  }
}

std::string armFaultNames(std::uint32_t flags) {
  std::string s;
  for (const auto& [bit, name] : {std::pair<std::uint32_t, const char*>{kArmFaultCommLost, "comm_lost"},
                                  {kArmFaultMotorError, "motor_error"},
                                  {kArmFaultBusOff, "bus_off"}})
    if (flags & bit) s += (s.empty() ? "" : "|") + std::string(name);
  return s.empty() ? "none" : s;
}

void printDamage(const std::string& prefix, const replay::RunLogReader& log) {
  if (!log.damaged()) return;
  std::string line;
  for (const char c : log.damage() + "\n") {
    if (c != '\n') {
      line += c;
      continue;
    }
    std::cerr << prefix << line << "\n";
    line.clear();
  }
}

std::string commandLine(const char* command, int argc, char** argv) {
  std::string s = std::string("locoman ") + command;
  const std::string rest = replay::joinCommandLine(argc, argv);
  return rest.empty() ? s : s + " " + rest;
}

}  // namespace locoman::cli
