#pragma once
/// @file
/// FNV-1a 64, the one hash of the project's state hashes (plant, bus, motor,
/// locomotion core). Fields are folded one by one (never struct bytes, which
/// would include padding).

#include <cstddef>
#include <cstdint>

#include "locoman/core/types.hpp"

namespace locoman {

inline constexpr std::uint64_t kFnvOffsetBasis = 14695981039346656037ULL;
inline constexpr std::uint64_t kFnvPrime = 1099511628211ULL;

/// Folds `n` bytes into an FNV-1a 64 hash `h` (start from kFnvOffsetBasis).
void fnv1a64(std::uint64_t& h, const void* data, std::size_t n);

/// Field-by-field FNV-1a 64 accumulator.
struct FieldHasher {
  std::uint64_t h = kFnvOffsetBasis;
  void u64(std::uint64_t v) { fnv1a64(h, &v, sizeof v); }
  void i64(std::int64_t v) { fnv1a64(h, &v, sizeof v); }
  void u8(std::uint8_t v) { fnv1a64(h, &v, 1); }
  void flag(bool v) { u8(v ? 1 : 0); }
  void f64(double v) { fnv1a64(h, &v, sizeof v); }
  void vec3(const Vec3& v) {
    for (int i = 0; i < 3; ++i) f64(v[i]);
  }
};

}  // namespace locoman
