#pragma once
/// @file
/// The project's one exception type, for errors outside the 1 kHz path
/// (configuration, files, set-up). The cycle itself reports through records.

#include <stdexcept>
#include <string>

namespace locoman {

/// Bad input: command line, configuration, files (the CLI exits 2).
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

/// The run itself failed after its input was accepted, e.g. its outputs
/// could not be written (the CLI exits 1, like a run that reports failure).
class RunFailure : public Error {
 public:
  explicit RunFailure(const std::string& what) : Error(what) {}
};

}  // namespace locoman
