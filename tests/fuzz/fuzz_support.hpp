#pragma once
// Shared by the libFuzzer targets (tests/fuzz/<name>_fuzz.cpp, each built as
// build-fuzz/fuzz_<name>, seeds in tests/fuzz/corpus/<name>/).
//
// A target feeds the input to a parser. locoman::Error is the parser saying
// "bad input" and is fine; anything else escaping (another exception type, a
// crash, a sanitizer report, a hang past -timeout) is a finding. A new
// text-format loader is one file:
//
//   #include "fuzz_support.hpp"
//   #include "locoman/mission/mission.hpp"
//   LOCOMAN_FUZZ_TEXT(text) { locoman::loadMissionFromString(text, "fuzz.yaml"); }

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <string>

#include "locoman/core/error.hpp"

namespace locoman::fuzz {

/// Aborts with a message: a property the target checks does not hold.
[[noreturn]] inline void finding(const char* what) {
  std::fprintf(stderr, "fuzz finding: %s\n", what);
  std::abort();
}

}  // namespace locoman::fuzz

/// Defines LLVMFuzzerTestOneInput with the input as `std::string text`;
/// locoman::Error thrown by the body is the expected rejection of bad input.
#define LOCOMAN_FUZZ_TEXT(text)                                                     \
  static void locomanFuzzBody(const std::string& text);                             \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) { \
    const std::string input(reinterpret_cast<const char*>(data), size);             \
    try {                                                                           \
      locomanFuzzBody(input);                                                       \
    } catch (const locoman::Error&) {                                               \
    }                                                                               \
    return 0;                                                                       \
  }                                                                                 \
  static void locomanFuzzBody(const std::string& text)
