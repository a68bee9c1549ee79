#pragma once
// Minimal strict option parser for the locoman subcommands: --name value and
// --flag; unknown options are errors.

#include <map>
#include <string>
#include <vector>

namespace locoman::cli {

struct OptionSpec {
  std::string name;      ///< without the leading "--"
  std::string metavar;   ///< empty for a flag
  std::string help;
  std::string default_value;
};

class Args {
 public:
  Args(std::string command, std::string summary, std::vector<OptionSpec> specs);
  /// Declares one required positional argument (e.g. RUN_DIR); call before parse().
  void expectPositional(std::string metavar, std::string help);
  /// Parses argv after the subcommand; returns false if --help was given (help printed).
  bool parse(int argc, char** argv);
  std::string get(const std::string& name) const;
  double getDouble(const std::string& name) const;
  long getInt(const std::string& name) const;
  bool flag(const std::string& name) const;
  bool given(const std::string& name) const;
  /// Every value given for a repeatable option (--set a=1 --set b=2), in order.
  std::vector<std::string> getAll(const std::string& name) const;
  /// The positional argument declared with expectPositional().
  const std::string& positional() const { return positional_value_; }
  std::string help() const;

 private:
  const OptionSpec* find(const std::string& name) const;
  std::string command_, summary_;
  std::vector<OptionSpec> specs_;
  std::map<std::string, std::string> values_;
  std::map<std::string, std::vector<std::string>> all_values_;
  std::string positional_metavar_, positional_help_, positional_value_;
  bool positional_given_ = false;
};

/// Options every simulation subcommand takes.
std::vector<OptionSpec> simulationOptions(std::vector<OptionSpec> extra);

}  // namespace locoman::cli
