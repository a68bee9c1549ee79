#pragma once
// What the run commands share for their run log (DIR/run.lmlog): the
// controller kinds this program builds and replays, the stop signals, the
// command line for the log header.

#include <csignal>
#include <cstdint>
#include <string>

#include "locoman/replay/controller_registry.hpp"
#include "locoman/replay/run_log_reader.hpp"

namespace locoman::cli {

/// "stand", "walk" (runtime) and "arm-bench" (hil).
const replay::ControllerRegistry& controllerRegistry();

/// SIGINT / SIGTERM set the flag; the run ends after the current cycle and closes its log.
void installStopSignals();
const volatile std::sig_atomic_t* stopFlag();
/// The stop signal received ("SIGINT", "SIGTERM"), empty if none.
std::string stopSignalName();

/// The arm driver's fault flags by name ("comm_lost|bus_off"; "none").
std::string armFaultNames(std::uint32_t flags);

/// Each line of a damaged log's damage() on stderr, after `prefix` (nothing for a whole log).
void printDamage(const std::string& prefix, const replay::RunLogReader& log);

/// "locoman <command> <args...>" for the log header (argv after the command).
std::string commandLine(const char* command, int argc, char** argv);

}  // namespace locoman::cli
