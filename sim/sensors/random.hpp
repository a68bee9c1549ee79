#pragma once
/// @file
/// The sensor models' random numbers: xoshiro256** (Blackman and Vigna,
/// "Scrambled linear pseudorandom number generators", 2021) seeded through
/// splitmix64, and a normal sampler of our own (Marsaglia's polar method with
/// a logarithm written out in arithmetic). Nothing here calls the standard
/// library's distributions or its libm transcendental functions (only sqrt,
/// which IEEE 754 rounds exactly), so one seed gives the same bits with every
/// compiler and standard library: a run log replays with noise on.
///
/// The generator is a plain value (copy = snapshot), fixed size, no heap.

#include <array>
#include <cstdint>

#include "locoman/core/field_visitor.hpp"

namespace locoman::sim {

/// splitmix64 step: advances `state` and returns the next output (used to seed).
std::uint64_t splitmix64(std::uint64_t& state);

/// ln(x) for finite x > 0, from arithmetic only (frexp/ldexp are exact):
/// x = m 2^e with m in [sqrt(1/2), sqrt(2)), ln m = 2 atanh((m-1)/(m+1)) as a
/// series. Relative error below 1e-15; not for the controller, for noise.
double portableLog(double x);

class Rng {
 public:
  Rng() : Rng(0) {}
  /// Seeds the four words from splitmix64(seed), as the authors recommend.
  explicit Rng(std::uint64_t seed);
  /// A stream for sub-model `stream` of `seed` (independent streams per
  /// sensor group, so a change to one group's noise does not shift another's).
  static Rng stream(std::uint64_t seed, std::uint64_t stream);

  std::uint64_t next();
  /// Uniform in [0, 1), 53 bits.
  double uniform();
  /// Standard normal N(0, 1) (polar method; the second value of a pair is kept).
  double normal();

  /// The generator's state, field by field (snapshots, hashes).
  void visitState(FieldVisitor& v) {
    visitArray(v, "s", s_);
    v.field({"has_spare"}, has_spare_);
    v.field({"spare"}, spare_);
  }

  bool operator==(const Rng& o) const {
    return s_ == o.s_ && has_spare_ == o.has_spare_ && spare_ == o.spare_;
  }

 private:
  std::array<std::uint64_t, 4> s_{};
  bool has_spare_ = false;
  double spare_ = 0.0;
};

inline void visit(FieldVisitor& v, Rng& r) { r.visitState(v); }

}  // namespace locoman::sim
