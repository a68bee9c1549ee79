#pragma once
/// @file
/// The project's one exception type, for errors outside the 1 kHz path
/// (configuration, files, set-up). The cycle itself reports through records.

#include <stdexcept>
#include <string>

namespace locoman {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace locoman
