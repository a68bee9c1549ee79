// The simulator's perception model for boxes and the door
// (sim/sensors/sensor_model.hpp): capture rate, latency, capture_tick,
// field of view, a held box unseen, dropouts, and the perception faults.

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <vector>

#include "sim/door_geometry.hpp"
#include "sim/sensors/sensor_model.hpp"
#include "support/sensor_truth.hpp"

namespace locoman {
namespace {

using sim::SensorFrame;
using sim::SensorModel;
using testing::sensorProfile;
using testing::varyingTruth;

// Perception as realistic.yaml has it (30 Hz, 50 ms), everything else ideal.
std::vector<std::string> camera(std::vector<std::string> more = {}) {
  std::vector<std::string> s = {"perception.capture_rate_hz=30", "perception.latency_s=0.05"};
  s.insert(s.end(), more.begin(), more.end());
  return s;
}

TEST(SensorPerception, ThirtyHertzFiftyMillisecondsLate) {
  SensorModel m(sensorProfile("ideal", camera()), 1);
  SensorFrame f;
  std::set<std::uint64_t> captures;
  std::uint64_t previous_capture = 0;
  for (std::uint64_t t = 0; t < 2000; ++t) {
    m.measure(varyingTruth(t), t, f);
    // Fresh exactly in the tick a new report arrives (its capture tick + the latency).
    EXPECT_EQ(f.boxes[0].fresh, f.boxes[0].valid && (t == 50 || f.boxes[0].capture_tick != previous_capture)) << t;
    if (f.boxes[0].fresh) {
      EXPECT_EQ(f.boxes[0].capture_tick + 50, t);
    }
    previous_capture = f.boxes[0].capture_tick;
    if (t < 50) {
      EXPECT_FALSE(f.boxes[0].valid) << t;  // nothing delivered before the first latency
      continue;
    }
    ASSERT_TRUE(f.boxes[0].valid) << t;
    const std::uint64_t c = f.boxes[0].capture_tick;
    EXPECT_GE(t - c, 50u) << t;                 // never younger than the latency
    EXPECT_LT(t - c, 50u + 34u) << t;           // and at most one capture period older
    // The report is the truth of its capture tick (no noise in this profile).
    EXPECT_EQ(f.boxes[0].position_m, varyingTruth(c).boxes[0].state.position_m);
    captures.insert(c);
  }
  // Captures in [0, 1950): 30 per second, evenly spaced (33 or 34 ticks).
  EXPECT_NEAR(static_cast<double>(captures.size()), 1950.0 * 30.0 / 1000.0, 1.0);
  std::uint64_t prev = *captures.begin();
  EXPECT_EQ(prev, 0u);
  for (auto it = std::next(captures.begin()); it != captures.end(); ++it) {
    EXPECT_TRUE(*it - prev == 33 || *it - prev == 34) << *it;
    prev = *it;
  }
}

TEST(SensorPerception, PositionAndAngleNoise) {
  SensorModel m(sensorProfile("ideal", {"perception.position_sigma_m=0.01", "perception.angle_sigma_rad=0.02"}), 8);
  SensorFrame f;
  const sim::Sensors s = varyingTruth(0);
  double sum = 0.0, sum2 = 0.0, angle2 = 0.0;
  const int n = 20000;
  for (int t = 0; t < n; ++t) {
    m.measure(s, t, f);
    const double e = f.boxes[0].position_m.x() - s.boxes[0].state.position_m.x();
    sum += e;
    sum2 += e * e;
    angle2 += std::pow(Eigen::AngleAxisd(f.boxes[0].orientation * s.boxes[0].state.orientation.conjugate()).angle(), 2);
  }
  EXPECT_NEAR(sum / n, 0.0, 4.0 * 0.01 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sum2 / n) / 0.01, 1.0, 0.03);
  EXPECT_NEAR(std::sqrt(angle2 / n / 3.0) / 0.02, 1.0, 0.03);  // 3 axes of 0.02 rad each
  EXPECT_EQ(f.boxes[0].position_sigma_m, 0.01);
  EXPECT_EQ(f.boxes[0].angle_sigma_rad, 0.02);
}

TEST(SensorPerception, NoViewBehindOrBeyondRange) {
  SensorModel m(sensorProfile("ideal", {"perception.fov_half_angle_rad=1.4", "perception.range_m=2.0"}), 1);
  SensorFrame f;
  for (std::uint64_t t = 0; t < 10; ++t) {
    sim::Sensors s = varyingTruth(t, 3);
    s.boxes[1].state.position_m = Vec3(-1.0, 0.2, 0.1);  // behind the trunk
    s.boxes[2].state.position_m = Vec3(3.0, 0.0, 0.1);   // ahead, but out of range
    m.measure(s, t, f);
    EXPECT_TRUE(f.boxes[0].valid);
    EXPECT_FALSE(f.boxes[1].valid);
    EXPECT_FALSE(f.boxes[2].valid);
  }
  // The view turns with the trunk: yawed by pi, box 1 is ahead and box 0 behind.
  for (std::uint64_t t = 10; t < 20; ++t) {
    sim::Sensors s = varyingTruth(t, 2);
    s.boxes[1].state.position_m = Vec3(-1.0, 0.2, 0.1);
    s.base.orientation = Quat(Eigen::AngleAxisd(M_PI, Vec3::UnitZ()));
    m.measure(s, t, f);
    EXPECT_EQ(f.boxes[0].capture_tick, 9u);  // held from before
    EXPECT_TRUE(f.boxes[1].valid);
    EXPECT_EQ(f.boxes[1].capture_tick, t);
  }
}

TEST(SensorPerception, HeldBoxIsNotSeenAndLastReportKept) {
  SensorModel m(sensorProfile("ideal", {"perception.occlude_held=true"}), 1);
  SensorFrame f;
  for (std::uint64_t t = 0; t < 100; ++t) {
    sim::Sensors s = varyingTruth(t);
    s.boxes[0].attached = t >= 40;
    m.measure(s, t, f);
    EXPECT_TRUE(f.boxes[0].valid);
    EXPECT_EQ(f.boxes[0].capture_tick, std::min<std::uint64_t>(t, 39));
    EXPECT_EQ(f.boxes[0].fresh, t < 40);
    EXPECT_EQ(f.boxes[1].capture_tick, t);
    EXPECT_EQ(f.gripper_holding, t >= 40);
  }
}

TEST(SensorPerception, PerceptionLostWindow) {
  SensorModel m(sensorProfile("ideal", camera({"faults.perception_lost.start_s=1.0",
                                               "faults.perception_lost.duration_s=2.0"})),
                1);
  SensorFrame f;
  std::uint64_t last_before = 0;
  for (std::uint64_t t = 0; t < 4000; ++t) {
    m.measure(varyingTruth(t, 1, true), t, f);
    const std::uint64_t c = f.boxes[0].capture_tick;
    if (t >= 50) {
      ASSERT_TRUE(f.boxes[0].valid);
    }
    EXPECT_FALSE(c >= 1000 && c < 3000) << "a capture of the lost window was delivered at " << t;
    if (t == 1049) last_before = c;
    // Through the window (plus the latency) the report ages: no new one arrives.
    if (t > 1050 && t < 3050) {
      EXPECT_EQ(c, last_before) << t;
    }
    if (t >= 3050 + 34) {
      EXPECT_LT(t - c, 50u + 34u) << t;  // back to normal
    }
  }
  EXPECT_LT(last_before, 1000u);
  EXPECT_GT(last_before, 950u);
}

TEST(SensorPerception, PerceptionBiasThreeCentimetres) {
  SensorModel m(sensorProfile("ideal", {"faults.perception_bias.start_s=0.1", "faults.perception_bias.duration_s=0.1",
                                        "faults.perception_bias.position_m=[0.03, 0.0, 0.0]"}),
                1);
  SensorFrame f;
  for (std::uint64_t t = 0; t < 300; ++t) {
    const sim::Sensors s = varyingTruth(t);
    m.measure(s, t, f);
    const Vec3 e = f.boxes[1].position_m - s.boxes[1].state.position_m;
    const bool biased = t >= 100 && t < 200;
    EXPECT_NEAR(e.x(), biased ? 0.03 : 0.0, 1e-12) << t;
    EXPECT_EQ(e.y(), 0.0);
  }
}

TEST(SensorPerception, DropoutProbabilityAndBursts) {
  SensorModel m(sensorProfile("ideal", {"perception.dropout_probability=0.2"}), 21);
  SensorFrame f;
  int fresh = 0;
  const int n = 20000;
  for (int t = 0; t < n; ++t) {
    m.measure(varyingTruth(t), t, f);
    fresh += f.boxes[0].capture_tick == static_cast<std::uint64_t>(t) && f.boxes[0].valid;
  }
  EXPECT_NEAR(static_cast<double>(fresh) / n, 0.8, 0.015);

  // Bursts: every capture can start one; while it lasts (0.1 s) no capture is delivered.
  SensorModel b(sensorProfile("ideal", {"perception.burst_probability=0.01", "perception.burst_s=0.1"}), 22);
  int lost = 0, gaps = 0;
  int longest = 0, prev = -1;
  for (int t = 0; t < n; ++t) {
    b.measure(varyingTruth(t), t, f);
    const bool is_fresh = f.boxes[0].capture_tick == static_cast<std::uint64_t>(t);
    lost += !is_fresh;
    if (is_fresh) {
      if (t - prev > 1) {
        ++gaps;
        EXPECT_EQ((t - prev - 1) % 100, 0) << t;  // whole bursts (one may follow the next at once)
      }
      longest = std::max(longest, t - prev - 1);
      prev = t;
    }
  }
  EXPECT_GT(gaps, 50);
  EXPECT_GE(longest, 100);
  // Expected lost fraction: (1 - p) / p = 99 fresh captures, then 100 lost ticks.
  EXPECT_NEAR(static_cast<double>(lost) / n, 100.0 / (99.0 + 100.0), 0.08);
}

TEST(SensorPerception, DoorObservedWhenInView) {
  DoorConfig door;
  door.enabled = true;
  door.hinge_position_m = Vec3(1.5, -0.45, 0.0);
  door.closed_direction = Vec3::UnitY();
  SensorModel m(sensorProfile("ideal", {"perception.fov_half_angle_rad=1.4", "perception.door_angle_sigma_rad=0.0"}),
                1, door);
  SensorFrame f;
  for (std::uint64_t t = 0; t < 20; ++t) {
    sim::Sensors s = varyingTruth(t, 0, true);
    if (t >= 10) s.base.orientation = Quat(Eigen::AngleAxisd(M_PI, Vec3::UnitZ()));  // turned away
    m.measure(s, t, f);
    EXPECT_TRUE(f.door.valid);
    EXPECT_EQ(f.door.capture_tick, std::min<std::uint64_t>(t, 9));
    const sim::Sensors c = varyingTruth(f.door.capture_tick, 0, true);
    EXPECT_EQ(f.door.angle_rad, c.door.angle_rad);
    EXPECT_EQ(f.door.rate_radps, c.door.velocity_radps);
    EXPECT_EQ(f.door.handle_angle_rad, c.door.handle_angle_rad);
  }
  // No door in the model's world: never observed.
  SensorModel none(sensorProfile("ideal"), 1);
  none.measure(varyingTruth(0, 0, true), 0, f);
  EXPECT_FALSE(f.door.valid);
}

}  // namespace
}  // namespace locoman
