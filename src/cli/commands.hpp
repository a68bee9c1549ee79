#pragma once
// The locoman subcommands; each lives in <name>_command.cpp.

namespace locoman::cli {

int standCommand(int argc, char** argv);
int walkCommand(int argc, char** argv);
int runCommand(int argc, char** argv);
int campaignCommand(int argc, char** argv);

int simMotorCommand(int argc, char** argv);
int armCommand(int argc, char** argv);

int viewCommand(int argc, char** argv);
int replayCommand(int argc, char** argv);
int diffCommand(int argc, char** argv);
int exportCommand(int argc, char** argv);

}  // namespace locoman::cli
