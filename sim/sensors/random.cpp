#include "sim/sensors/random.hpp"

#include <cmath>

namespace locoman::sim {

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double portableLog(double x) {
  int e = 0;
  double m = std::frexp(x, &e);  // x = m 2^e, m in [0.5, 1)
  constexpr double kSqrtHalf = 0.70710678118654752440;
  if (m < kSqrtHalf) {
    m = std::ldexp(m, 1);
    --e;
  }
  // m in [sqrt(1/2), sqrt(2)): s = (m-1)/(m+1), |s| <= 0.1716, s^2 <= 0.0295.
  const double s = (m - 1.0) / (m + 1.0);
  const double s2 = s * s;
  // atanh(s) = s (1 + s^2/3 + s^4/5 + ...); 12 terms leave < 1e-17 relative.
  static constexpr double kInvOdd[12] = {1.0 / 23, 1.0 / 21, 1.0 / 19, 1.0 / 17, 1.0 / 15, 1.0 / 13,
                                         1.0 / 11, 1.0 / 9,  1.0 / 7,  1.0 / 5,  1.0 / 3,  1.0};
  double sum = 0.0;
  for (double c : kInvOdd) sum = sum * s2 + c;
  constexpr double kLn2 = 0.69314718055994530942;
  return 2.0 * s * sum + static_cast<double>(e) * kLn2;
}

Rng::Rng(std::uint64_t seed) {
  std::uint64_t sm = seed;
  for (auto& w : s_) w = splitmix64(sm);
}

Rng Rng::stream(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t sm = seed ^ (0xD1B54A32D192ED03ull * (stream + 1));
  return Rng(splitmix64(sm));
}

namespace {
inline std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
}  // namespace

std::uint64_t Rng::next() {
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double Rng::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

double Rng::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u = 0.0, v = 0.0, s = 0.0;
  do {
    u = 2.0 * uniform() - 1.0;
    v = 2.0 * uniform() - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double f = std::sqrt(-2.0 * portableLog(s) / s);
  spare_ = v * f;
  has_spare_ = true;
  return u * f;
}

}  // namespace locoman::sim
