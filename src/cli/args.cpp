#include "args.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "locoman/core/error.hpp"
#include "locoman/core/input_file.hpp"
#include "locoman/core/tick.hpp"
#include "locoman/runtime/output_dir.hpp"

namespace locoman::cli {
namespace {

std::string numText(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// strtod over the whole string; false for empty or trailing text.
bool parseNumber(const std::string& v, double& out) {
  if (v.empty()) return false;
  char* end = nullptr;
  out = std::strtod(v.c_str(), &end);
  return *end == '\0';
}

}  // namespace

Args::Args(std::string command, std::string summary, std::vector<OptionSpec> specs)
    : command_(std::move(command)), summary_(std::move(summary)), specs_(std::move(specs)) {}

void Args::expectPositional(std::string metavar, std::string help) {
  positional_metavar_ = std::move(metavar);
  positional_help_ = std::move(help);
}

const OptionSpec* Args::find(const std::string& name) const {
  for (const auto& s : specs_)
    if (s.name == name) return &s;
  return nullptr;
}

OptionKind Args::kindOf(const OptionSpec& s) const {
  if (s.kind != OptionKind::kAuto) return s.kind;
  if (s.metavar.empty()) return OptionKind::kFlag;
  if (s.metavar == "FILE") return OptionKind::kInputFile;
  if (s.metavar == "S") return OptionKind::kDuration;
  return OptionKind::kText;
}

bool Args::parse(int argc, char** argv) {
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::cout << help();
      return false;
    }
    if (a.rfind("--", 0) != 0) {
      if (positional_metavar_.empty() || positional_given_) throw Error("unexpected argument '" + a + "' (options are --name VALUE; see --help)");
      positional_value_ = a;
      positional_given_ = true;
      continue;
    }
    std::string name = a.substr(2), value;
    const auto eq = name.find('=');
    bool inline_value = eq != std::string::npos;
    if (inline_value) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    const OptionSpec* spec = find(name);
    if (!spec) throw Error("unknown option '--" + name + "' (see --help)");
    if (values_.count(name) && kindOf(*spec) != OptionKind::kRepeatedText) throw Error("option --" + name + " given more than once");
    if (kindOf(*spec) == OptionKind::kFlag) {
      if (inline_value) throw Error("option --" + name + " is a flag and takes no value");
      values_[name] = "1";
      continue;
    }
    if (!inline_value) {
      if (i + 1 >= argc) throw Error("option --" + name + " needs a value (" + spec->metavar + ")");
      const std::string next = argv[i + 1];
      if (next.rfind("--", 0) == 0 && next.size() > 2)
        throw Error("option --" + name + " needs a value (" + spec->metavar + "), but the next argument is the option '" +
                    next + "' (write --" + name + "=VALUE for a value starting with '--')");
      value = next;
      ++i;
    }
    values_[name] = value;
    all_values_[name].push_back(value);
  }
  if (!positional_metavar_.empty() && !positional_given_)
    throw Error("missing " + positional_metavar_ + " (see --help)");
  for (const auto& s : specs_) validate(s);
  return true;
}

void Args::validate(const OptionSpec& s) const {
  const bool is_given = given(s.name);
  const std::string v = get(s.name);
  if (!is_given && v.empty()) return;  // an optional option left out
  const std::string label = "--" + s.name + " '" + v + "'" + (is_given ? "" : " (the default)") + ": ";
  switch (kindOf(s)) {
    case OptionKind::kNumber:
      getDouble(s.name);
      break;
    case OptionKind::kDuration:
    case OptionKind::kDurationOrUntilStopped:
    case OptionKind::kDurationOrZero:
      getDuration(s.name);
      break;
    case OptionKind::kInputFile:
      try {
        checkInputFile(v, kMaxConfigFileBytes, "configuration file");
      } catch (const Error& e) {
        throw Error("--" + s.name + (is_given ? "" : " (default)") + ": " + e.what());
      }
      break;
    case OptionKind::kOutputDir:
      try {
        validateOutputDir(v);
      } catch (const Error& e) {
        throw Error(label + e.what());
      }
      break;
    default:
      break;
  }
}

bool Args::given(const std::string& name) const { return values_.count(name) > 0; }

std::vector<std::string> Args::getAll(const std::string& name) const {
  auto it = all_values_.find(name);
  return it == all_values_.end() ? std::vector<std::string>{} : it->second;
}

std::string Args::get(const std::string& name) const {
  auto it = values_.find(name);
  if (it != values_.end()) return it->second;
  const OptionSpec* spec = find(name);
  if (!spec) throw Error("internal: option --" + name + " not declared");
  return spec->default_value;
}

double Args::getDouble(const std::string& name) const {
  const std::string v = get(name);
  double d = 0.0;
  if (!parseNumber(v, d)) throw Error("--" + name + " expects a number, got '" + v + "'");
  if (!std::isfinite(d)) throw Error("--" + name + " expects a finite number, got '" + v + "'");
  return d;
}

double Args::getDouble(const std::string& name, double min, double max, const std::string& limit_source) const {
  const double d = getDouble(name);
  if (d < min || d > max)
    throw Error("--" + name + " " + get(name) + " is outside [" + numText(min) + ", " + numText(max) + "]" +
                (limit_source.empty() ? "" : " (" + limit_source + ")"));
  return d;
}

long Args::getInt(const std::string& name) const {
  const std::string v = get(name);
  char* end = nullptr;
  errno = 0;
  const long d = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || errno == ERANGE) throw Error("--" + name + " expects an integer, got '" + v + "'");
  return d;
}

Duration Args::getDuration(const std::string& name) const {
  const OptionSpec* spec = find(name);
  if (!spec) throw Error("internal: option --" + name + " not declared");
  const bool may_be_unbounded = kindOf(*spec) == OptionKind::kDurationOrUntilStopped;
  const bool may_be_zero = may_be_unbounded || kindOf(*spec) == OptionKind::kDurationOrZero;
  const std::string v = get(name);
  double s = 0.0;
  if (!parseNumber(v, s) || std::isnan(s)) throw Error("--" + name + " expects a duration in seconds, got '" + v + "'");
  Duration d;
  if (may_be_zero && s == 0.0) {
    d.until_stopped = may_be_unbounded;
    d.zero = true;
    return d;
  }
  const std::string range = "[" + numText(kTickSeconds) + ", " + numText(kMaxRunSeconds) + "] s" +
                            (may_be_unbounded ? ", or 0 to run until stopped" : may_be_zero ? ", or 0 for the default (see --help)" : "");
  if (!(s <= kMaxRunSeconds))
    throw Error("--" + name + " " + v + " is longer than the longest run of " + numText(kMaxRunSeconds) +
                " s (allowed: " + range + ")");
  if (!(s >= kTickSeconds))
    throw Error("--" + name + " " + v + " is shorter than one tick of " + numText(kTickSeconds) + " s (allowed: " +
                range + ")");
  d.ticks = static_cast<std::uint64_t>(std::llround(s / kTickSeconds));
  d.seconds = static_cast<double>(d.ticks) * kTickSeconds;
  return d;
}

bool Args::flag(const std::string& name) const { return given(name); }

std::string Args::help() const {
  std::ostringstream s;
  s << "usage: locoman " << command_ << (positional_metavar_.empty() ? "" : " " + positional_metavar_) << " [options]\n"
    << summary_ << "\n\n";
  if (!positional_metavar_.empty()) {
    std::string left = "  " + positional_metavar_;
    if (left.size() < 28) left.resize(28, ' ');
    s << "arguments:\n" << left << " " << positional_help_ << "\n\n";
  }
  s << "options:\n";
  for (const auto& o : specs_) {
    std::string left = "  --" + o.name + (o.metavar.empty() ? "" : " " + o.metavar);
    if (left.size() < 28) left.resize(28, ' ');
    s << left << " " << o.help;
    if (!o.default_value.empty()) s << " (default: " << o.default_value << ")";
    s << "\n";
  }
  std::string left = "  --help";
  left.resize(28, ' ');
  s << left << " show this help\n";
  s << "\nexit status: 0 success, 1 the run failed, 2 bad input (nothing ran)\n";
  return s.str();
}

OptionSpec durationOption(std::string name, std::string help, std::string default_value) {
  return {std::move(name), "S", std::move(help), std::move(default_value), OptionKind::kDuration};
}

std::vector<OptionSpec> simulationOptions(std::vector<OptionSpec> extra) {
  std::vector<OptionSpec> specs = {
      {"robot", "FILE", "robot configuration", "config/robot/aliengo.yaml"},
      {"world", "FILE", "simulated world (ground, objects, door)", "config/world/default.yaml"},
      {"out", "DIR", "output folder (summary.json, timeseries.csv, can.log)", "out", OptionKind::kOutputDir},
      {"sensors", "NAME", "the simulator's sensor profile: config/sensors/NAME.yaml or a path", "realistic"},
      {"set", "PATH=VALUE",
       "override a sensor profile value (sensors.imu.gyro.noise_density=0), the seed (sensors.seed=7) or a state "
       "estimator value (estimation.filter=linear_kf); repeatable",
       "", OptionKind::kRepeatedText},
  };
  for (auto& e : extra) specs.push_back(std::move(e));
  return specs;
}

}  // namespace locoman::cli
