#pragma once
/// @file
/// The one option parser of the locoman subcommands: --name value,
/// --name=value and --flag. Everything a command reads from its command line
/// is validated here, in parse(), before the command does any work:
/// - unknown options, a repeated option, a missing value (also when the next
///   argument is another option: `--seconds --out DIR`) are errors;
/// - each option has a kind (OptionKind) whose value, given or default, is
///   checked with a message naming the option: durations (one range shared by
///   every command, at least one tick), numbers (finite), input files
///   (core/input_file.hpp: exists, regular, readable, size cap), output
///   folders (runtime/output_dir.hpp: not empty, not the root, not a file).
/// Errors are locoman::Error (exit status kExitBadInput).

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace locoman::cli {

/// Exit status of every locoman command (README "Exit status").
enum ExitCode : int {
  kExitOk = 0,         ///< the run completed and succeeded (or --help)
  kExitRunFailed = 1,  ///< the run started and failed (fell, fault, outputs not written, ...)
  kExitBadInput = 2,   ///< bad command line, configuration or input file; nothing ran
};

enum class OptionKind {
  kAuto,       ///< from the metavar: "" flag, "FILE" input file, "S" duration, else text
  kText,
  kRepeatedText,  ///< text that may be given more than once (Args::getAll), e.g. --set
  kNumber,     ///< a finite number
  kDuration,   ///< seconds in [one tick, kMaxRunSeconds]; rounded to whole ticks
  kDurationOrUntilStopped,  ///< kDuration, or 0: until stopped (hardware only)
  kDurationOrZero,  ///< kDuration, or 0: the command's own default length (Duration::zero)
  kInputFile,  ///< a readable regular file of at most kMaxConfigFileBytes
  kOutputDir,  ///< an output folder (validateOutputDir)
  kFlag,
};

struct OptionSpec {
  std::string name;      ///< without the leading "--"
  std::string metavar;   ///< empty for a flag
  std::string help;
  std::string default_value;
  OptionKind kind = OptionKind::kAuto;
};

/// A validated duration: whole ticks of the one base tick (core/tick.hpp).
struct Duration {
  std::uint64_t ticks = 0;     ///< >= 1 unless until_stopped
  double seconds = 0.0;        ///< ticks * kTickSeconds (the value actually used)
  bool until_stopped = false;  ///< only for kDurationOrUntilStopped given 0
  bool zero = false;           ///< 0 given to a kDurationOrUntilStopped / kDurationOrZero option
};

class Args {
 public:
  Args(std::string command, std::string summary, std::vector<OptionSpec> specs);
  /// Declares one required positional argument (e.g. RUN_DIR); call before parse().
  void expectPositional(std::string metavar, std::string help);
  /// Parses and validates argv after the subcommand; returns false if --help
  /// was given (help printed). Throws Error naming the option.
  bool parse(int argc, char** argv);
  std::string get(const std::string& name) const;
  /// A finite number (Error otherwise).
  double getDouble(const std::string& name) const;
  /// A finite number in [min, max]; `limit_source` (may be empty) says where
  /// the limits come from, e.g. "start.max_speed_mps in FILE".
  double getDouble(const std::string& name, double min, double max, const std::string& limit_source = "") const;
  long getInt(const std::string& name) const;
  /// A duration option (kind kDuration / kDurationOrUntilStopped, or metavar "S").
  Duration getDuration(const std::string& name) const;
  bool flag(const std::string& name) const;
  bool given(const std::string& name) const;
  /// Every value given for a repeatable option (--set a=1 --set b=2), in order.
  std::vector<std::string> getAll(const std::string& name) const;
  /// The positional argument declared with expectPositional().
  const std::string& positional() const { return positional_value_; }
  std::string help() const;

 private:
  const OptionSpec* find(const std::string& name) const;
  OptionKind kindOf(const OptionSpec& s) const;
  void validate(const OptionSpec& s) const;
  std::string command_, summary_;
  std::vector<OptionSpec> specs_;
  std::map<std::string, std::string> values_;
  std::map<std::string, std::vector<std::string>> all_values_;
  std::string positional_metavar_, positional_help_, positional_value_;
  bool positional_given_ = false;
};

/// A duration option ("S" seconds of simulated or real time).
OptionSpec durationOption(std::string name, std::string help, std::string default_value);

/// Options every simulation subcommand takes (--robot, --world, --out).
std::vector<OptionSpec> simulationOptions(std::vector<OptionSpec> extra);

}  // namespace locoman::cli
