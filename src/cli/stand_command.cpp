#include <iostream>

#include "args.hpp"
#include "commands.hpp"

namespace locoman::cli {

int standCommand(int argc, char** argv) {
  Args args("stand", "Stand the simulated robot up from a crouch with a joint PD controller and hold it.",
            simulationOptions({{"seconds", "S", "simulated time", "10"}}));
  if (!args.parse(argc, argv)) return 0;
  std::cerr << "stand: simulator not built yet\n";
  return 1;
}

}  // namespace locoman::cli
