#include "run_log_support.hpp"

#include <iostream>

#include "hil/arm_bench_replay.hpp"
#include "locoman/replay/run_log_writer.hpp"

namespace locoman::cli {
namespace {

volatile std::sig_atomic_t g_stop = 0;
void onStopSignal(int) { g_stop = 1; }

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
