#include "args.hpp"

#include <cstdlib>
#include <iostream>
#include <sstream>

#include "locoman/core/error.hpp"

namespace locoman::cli {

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

bool Args::parse(int argc, char** argv) {
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::cout << help();
      return false;
    }
    if (a.rfind("--", 0) != 0) {
      if (positional_metavar_.empty() || positional_given_) throw Error("unexpected argument '" + a + "'");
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
    if (spec->metavar.empty()) {
      values_[name] = "1";
      continue;
    }
    if (!inline_value) {
      if (i + 1 >= argc) throw Error("option --" + name + " needs a value");
      value = argv[++i];
    }
    values_[name] = value;
    all_values_[name].push_back(value);
  }
  if (!positional_metavar_.empty() && !positional_given_)
    throw Error("missing " + positional_metavar_ + " (see --help)");
  return true;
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
  char* end = nullptr;
  const double d = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0') throw Error("--" + name + " expects a number, got '" + v + "'");
  return d;
}

long Args::getInt(const std::string& name) const {
  const std::string v = get(name);
  char* end = nullptr;
  const long d = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0') throw Error("--" + name + " expects an integer, got '" + v + "'");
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
  return s.str();
}

std::vector<OptionSpec> simulationOptions(std::vector<OptionSpec> extra) {
  std::vector<OptionSpec> specs = {
      {"robot", "FILE", "robot configuration", "config/robot/aliengo.yaml"},
      {"world", "FILE", "simulated world (ground, objects, door)", "config/world/default.yaml"},
      {"out", "DIR", "output folder (summary.json, timeseries.csv, can.log)", "out"},
  };
  for (auto& e : extra) specs.push_back(std::move(e));
  return specs;
}

}  // namespace locoman::cli
