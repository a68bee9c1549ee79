#pragma once
/// @file
/// Eigen aliases and robot-wide constants shared by every layer.

#include <Eigen/Dense>
#include <array>
#include <cstddef>
#include <cstdint>

namespace locoman {

using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;
using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;

/// Legs in Unitree order: front-right, front-left, rear-right, rear-left.
constexpr int kNumLegs = 4;
constexpr int kJointsPerLeg = 3;  ///< hip (abduction, about x), thigh (y), calf (y)
constexpr int kNumLegJoints = kNumLegs * kJointsPerLeg;

enum class Leg : int { kFR = 0, kFL = 1, kRR = 2, kRL = 3 };

/// +1 for legs on the left (y > 0), -1 on the right.
constexpr double legSideSign(int leg) { return (leg == 1 || leg == 3) ? 1.0 : -1.0; }
/// +1 for front legs (x > 0), -1 for rear legs.
constexpr double legFrontSign(int leg) { return (leg == 0 || leg == 1) ? 1.0 : -1.0; }

using LegJointArray = std::array<double, kNumLegJoints>;

}  // namespace locoman
