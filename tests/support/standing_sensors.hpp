#pragma once
// The sensor readings of a robot standing still, level, on flat ground with
// the given joints (hand-built controller inputs in unit tests): the IMU
// valid and at rest (identity attitude, zero rate, specific force +g up),
// each foot carrying a quarter of the weight. The controller's estimator then
// finds the trunk at the height the legs give, at rest.

#include "locoman/model/robot_model.hpp"
#include "locoman/runtime/cycle_records.hpp"

namespace locoman::test {

inline void setStandingSensors(CycleInput& in, const RobotModel& model) {
  in.imu = ImuReading{};
  in.imu.valid = true;
  in.imu.accel_mps2 = Vec3(0.0, 0.0, model.gravity());
  for (double& f : in.foot_force_n) f = 0.25 * model.totalMass() * model.gravity();
}

}  // namespace locoman::test
