#include <gtest/gtest.h>

#include <cmath>

#include "locoman/core/rotation.hpp"

using namespace locoman;

namespace {

// Angular velocity from R(t) by central differences: [w]x = Rdot R^T.
Vec3 numericOmega(const Vec3& rpy, const Vec3& rpy_dot) {
  const double h = 1e-6;
  const Mat3 Rp = rotationFromEuler(rpy + h * rpy_dot);
  const Mat3 Rm = rotationFromEuler(rpy - h * rpy_dot);
  const Mat3 W = (Rp - Rm) / (2 * h) * rotationFromEuler(rpy).transpose();
  return Vec3(W(2, 1), W(0, 2), W(1, 0));
}

}  // namespace

TEST(Rotation, EulerRoundTrip) {
  for (double r = -1.2; r <= 1.2; r += 0.3)
    for (double p = -1.3; p <= 1.3; p += 0.325)
      for (double y = -3.0; y <= 3.0; y += 0.75) {
        const Vec3 rpy(r, p, y);
        EXPECT_LT((eulerFromRotation(rotationFromEuler(rpy)) - rpy).norm(), 1e-12);
        EXPECT_LT((eulerFromQuaternion(quaternionFromEuler(rpy)) - rpy).norm(), 1e-12);
      }
}

TEST(Rotation, ZyxOrderAndFrames) {
  // Yaw by +90 deg maps body x to world y (REP-103, z up).
  const Vec3 v = rotationFromEuler(Vec3(0, 0, M_PI / 2)) * Vec3::UnitX();
  EXPECT_NEAR(v.y(), 1.0, 1e-12);
  // Positive pitch lowers the nose: body x gets a negative world z.
  EXPECT_LT((rotationFromEuler(Vec3(0, 0.3, 0)) * Vec3::UnitX()).z(), 0.0);
}

TEST(Rotation, EulerRateMapMatchesNumericDifferentiation) {
  const Vec3 rates[] = {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(0.3, -0.7, 1.1)};
  for (double r = -0.9; r <= 0.9; r += 0.45)
    for (double p = -1.0; p <= 1.0; p += 0.5)
      for (double y = -2.5; y <= 2.5; y += 1.25)
        for (const Vec3& rd : rates) {
          const Vec3 rpy(r, p, y);
          const Vec3 omega = eulerRateToWorldOmega(rpy) * rd;
          EXPECT_LT((omega - numericOmega(rpy, rd)).norm(), 1e-7);
          EXPECT_LT((worldOmegaToEulerRate(rpy) * omega - rd).norm(), 1e-10);
        }
}

TEST(Rotation, SkewIsCrossProduct) {
  const Vec3 a(0.3, -1.2, 2.0), b(-0.7, 0.4, 1.5);
  EXPECT_LT((skew(a) * b - a.cross(b)).norm(), 1e-15);
}

TEST(Rotation, WrapAngle) {
  EXPECT_NEAR(wrapAngle(3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrapAngle(-M_PI / 2 - 4 * M_PI), -M_PI / 2, 1e-12);
  EXPECT_NEAR(wrapAngle(0.25), 0.25, 1e-15);
}
