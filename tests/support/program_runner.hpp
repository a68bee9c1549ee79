#pragma once
/// @file
/// Running the program under test from a test: a shell command's exit code
/// and output, this build's `locoman` (LOCOMAN_BINARY, set per test target by
/// CMakeLists.txt), fresh temporary directories, whole files, and values of
/// the run summary's JSON.

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <utility>

namespace locoman::test {

struct CommandResult {
  int exit_code = -1;  ///< the command's exit code; 128 + signal if a signal ended it; -1 if it did not start
  std::string output;  ///< stdout and stderr, interleaved as written
};

/// Runs `cmd` through the shell with stderr joined to stdout.
inline CommandResult runCommand(const std::string& cmd) {
  CommandResult r;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  const int st = pclose(p);
  r.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : (WIFSIGNALED(st) ? 128 + WTERMSIG(st) : -1);
  return r;
}

/// The same, as exit code with the output in `output`.
inline int runCommand(const std::string& cmd, std::string& output) {
  CommandResult r = runCommand(cmd);
  output = std::move(r.output);
  return r.exit_code;
}

#ifdef LOCOMAN_BINARY
/// Runs this build's locoman with `args` (shell words).
inline CommandResult runLocoman(const std::string& args) { return runCommand(std::string(LOCOMAN_BINARY) + " " + args); }
#endif

/// An empty directory <temp>/<suite>/<name> (removed and made again).
inline std::filesystem::path freshTempDir(const std::string& suite, const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() / suite / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// The file's bytes; empty if it cannot be read.
inline std::string readFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

/// The number of the first `"name": value` in a JSON text; NaN when absent or null.
inline double jsonNumber(const std::string& json, const std::string& name) {
  const std::regex re("\"" + name + "\": (-?[0-9.eE+-]+)");
  std::smatch m;
  if (!std::regex_search(json, m, re)) return std::nan("");
  return std::stod(m[1]);
}

/// The string of the first `"name": "value"` in a JSON text; empty when absent.
inline std::string jsonString(const std::string& json, const std::string& name) {
  const std::regex re("\"" + name + "\": \"([^\"]*)\"");
  std::smatch m;
  return std::regex_search(json, m, re) ? std::string(m[1]) : std::string();
}

}  // namespace locoman::test
