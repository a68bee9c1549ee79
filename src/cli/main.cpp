// locoman: one program, one subcommand per task. `locoman <command> --help`.
// Exit status of every command (args.hpp ExitCode): 0 success, 1 the run
// failed, 2 bad input. A locoman::Error is bad input, a RunFailure or any
// other exception a failed run.

#include <cstring>
#include <iostream>
#include <string>

#include "args.hpp"
#include "commands.hpp"
#include "locoman/core/error.hpp"
#include "locoman/runtime/output_dir.hpp"

namespace {

struct Command {
  const char* name;
  const char* summary;
  int (*run)(int, char**);
};

const Command kCommands[] = {
    {"run", "run a mission file (stand, approach, grasp, lift, carry, place, open a door ...) in simulation", locoman::cli::runCommand},
    {"campaign", "a robustness campaign: many runs of a mission over axes of --set values, on local, GNU parallel or Slurm", locoman::cli::campaignCommand},
    {"stand", "stand the simulated robot up from a crouch and hold it", locoman::cli::standCommand},
    {"walk", "walk in simulation with the convex-MPC walking controller", locoman::cli::walkCommand},
    {"sim-motor", "serve the simulated MIT arm motor (ODE arm rig, real time) on a CAN interface", locoman::cli::simMotorCommand},
    {"arm", "arm bench over CAN: enable, zero, follow a trajectory, hold, disable", locoman::cli::armCommand},
    {"view", "write a run's self-contained HTML viewer page (3D playback, plots, summary)", locoman::cli::viewCommand},
    {"replay", "replay a run log: --verify bit for bit, or step through it in the debugger", locoman::cli::replayCommand},
    {"diff", "the first cycle where two run logs differ", locoman::cli::diffCommand},
    {"export", "export a run log as CSV or candump", locoman::cli::exportCommand},
};

void usage() {
  std::cout << "usage: locoman <command> [options]   (locoman <command> --help)\n\ncommands:\n";
  for (const auto& c : kCommands) {
    std::string n = c.name;
    n.resize(12, ' ');
    std::cout << "  " << n << " " << c.summary << "\n";
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace locoman::cli;
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    usage();
    return argc < 2 ? kExitBadInput : kExitOk;
  }
  for (const auto& c : kCommands) {
    if (std::strcmp(argv[1], c.name) == 0) {
      // The command's own error first, then what its output folder could not do on the way out.
      auto secondary = [] {
        for (const std::string& m : locoman::takeDeferredOutputMessages()) std::cerr << m << "\n";
      };
      try {
        return c.run(argc - 2, argv + 2);
      } catch (const locoman::RunFailure& e) {
        std::cerr << "locoman " << c.name << ": run failed: " << e.what() << "\n";
        secondary();
        return kExitRunFailed;
      } catch (const locoman::Error& e) {
        std::cerr << "locoman " << c.name << ": error: " << e.what() << "\n";
        secondary();
        return kExitBadInput;
      } catch (const std::exception& e) {
        std::cerr << "locoman " << c.name << ": unexpected error: " << e.what() << "\n";
        secondary();
        return kExitRunFailed;
      }
    }
  }
  std::cerr << "locoman: unknown command '" << argv[1] << "'\n";
  usage();
  return kExitBadInput;
}
