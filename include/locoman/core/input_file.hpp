#pragma once
/// @file
/// The one place input files are checked before they are parsed: it must
/// exist, be a regular file (not a folder, FIFO or device), be readable and
/// be no larger than a cap, so a wrong path gives a clear message naming the
/// file instead of a library exception, and a huge file cannot take the
/// memory of the parser. Set-up time only, never inside a cycle.

#include <cstddef>
#include <string>

namespace locoman {

/// Cap for YAML configuration files (config, mission): the shipped files are
/// a few kB; yaml-cpp needs about 200 bytes of memory per input byte.
constexpr std::size_t kMaxConfigFileBytes = 1u << 20;

/// Throws Error "<path>: <reason>" unless `path` names a readable regular file
/// of at most `max_bytes` bytes. `what` names the kind of file in messages
/// ("configuration file", "candump log"). Returns the size in bytes.
std::size_t checkInputFile(const std::string& path, std::size_t max_bytes, const std::string& what);

/// checkInputFile, then the whole content.
std::string readInputFile(const std::string& path, std::size_t max_bytes, const std::string& what);

}  // namespace locoman
