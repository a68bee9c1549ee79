#pragma once
/// @file
/// The one linear interpolation: a + (b - a) * w, for scalars and Eigen
/// vectors alike. Exactly `a` at w = 0; at w = 1 it is b up to the rounding
/// of (b - a). The plan sampler's force and gripper references still use
/// (1 - w) * a + w * b (exact at w = 1, different in the last bit elsewhere):
/// moved to lerp(), every shipped manipulation run changes from its first plan
/// sample on (plan_sample.cpp), so that waits for a change that accepts new runs.

namespace locoman {

template <typename T>
T lerp(const T& a, const T& b, double w) {
  return a + (b - a) * w;
}

}  // namespace locoman
