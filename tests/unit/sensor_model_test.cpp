// The simulator's proprioceptive sensor models (sim/sensors/sensor_model.hpp):
// IMU, encoders, torque estimate, foot force, latency, IMU faults; and the
// random source they draw from (sim/sensors/random.hpp).

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sim/sensors/random.hpp"
#include "sim/sensors/sensor_model.hpp"
#include "support/sensor_truth.hpp"

namespace locoman {
namespace {

using sim::SensorFrame;
using sim::SensorModel;
using testing::sensorProfile;
using testing::varyingTruth;

struct Stats {
  double mean = 0.0, sigma = 0.0;
};

Stats statsOf(const std::vector<double>& x) {
  Stats s;
  for (double v : x) s.mean += v;
  s.mean /= static_cast<double>(x.size());
  for (double v : x) s.sigma += (v - s.mean) * (v - s.mean);
  s.sigma = std::sqrt(s.sigma / static_cast<double>(x.size() - 1));
  return s;
}

TEST(SensorRandom, PortableLogMatchesTheLibrary) {
  for (double x : {1e-300, 1e-20, 0.001, 0.3, 0.7071, 0.99999, 1.0, 1.5, 2.0, 1234.5, 1e200}) {
    const double ref = std::log(x);
    EXPECT_NEAR(sim::portableLog(x), ref, 2e-15 * std::max(1.0, std::abs(ref))) << x;
  }
}

TEST(SensorRandom, NormalHasUnitMomentsAndSeedsDecide) {
  sim::Rng a(42), b(42), c(43);
  std::vector<double> x;
  double m4 = 0.0;
  bool differs = false;
  for (int i = 0; i < 200000; ++i) {
    const double v = a.normal();
    EXPECT_EQ(v, b.normal());
    differs = differs || v != c.normal();
    x.push_back(v);
    m4 += v * v * v * v;
  }
  const Stats s = statsOf(x);
  EXPECT_NEAR(s.mean, 0.0, 0.01);
  EXPECT_NEAR(s.sigma, 1.0, 0.01);
  EXPECT_NEAR(m4 / x.size(), 3.0, 0.06);  // kurtosis of a normal
  EXPECT_TRUE(differs);
  // Fixed values: the stream is part of the replay contract (a change shows here).
  EXPECT_EQ(sim::Rng(1).next(), 12966619160104079557ull);
  sim::Rng r(1);
  EXPECT_EQ(r.normal(), 1.8843961047879769);
  EXPECT_EQ(r.normal(), 0.18978089448693036);
}

TEST(SensorModel, IdealProfileReproducesTheTruth) {
  SensorModel m(sensorProfile("ideal"), 7);
  SensorFrame f;
  for (std::uint64_t t = 0; t < 500; ++t) {
    const sim::Sensors s = varyingTruth(t);
    m.measure(s, t, f);
    ASSERT_EQ(f.tick, t);
    EXPECT_TRUE(f.imu_valid);
    EXPECT_FALSE(f.imu_saturated);
    EXPECT_EQ(f.imu_orientation.coeffs(), s.imu.orientation.coeffs());
    EXPECT_EQ(f.imu_gyro_radps, s.imu.gyro_radps);
    EXPECT_EQ(f.imu_accel_mps2, s.imu.accel_mps2);
    EXPECT_EQ(f.q_rad, s.q_rad);
    EXPECT_EQ(f.qd_radps, s.qd_radps);
    EXPECT_EQ(f.tau_est_nm, s.tau_nm);
    for (int leg = 0; leg < kNumLegs; ++leg) {
      EXPECT_EQ(f.foot_force_n[leg], s.foot_force_world_n[leg].z());
      EXPECT_EQ(f.foot_contact[leg], s.foot_contact[leg]);
    }
    for (int b = 0; b < 2; ++b) {
      EXPECT_TRUE(f.boxes[b].valid);
      EXPECT_TRUE(f.boxes[b].fresh);
      EXPECT_EQ(f.boxes[b].capture_tick, t);
      EXPECT_EQ(f.boxes[b].position_m, s.boxes[b].state.position_m);
      EXPECT_EQ(f.boxes[b].orientation.coeffs(), s.boxes[b].state.orientation.coeffs());
      EXPECT_EQ(f.boxes[b].position_sigma_m, 0.0);
    }
    EXPECT_FALSE(f.boxes[2].valid);
    EXPECT_FALSE(f.door.valid);  // no door in this world
  }
}

// Bit for bit, down to the sign of a zero (a run with `ideal` equals one with the truth).
TEST(SensorModel, IdealProfileKeepsNegativeZeros) {
  SensorModel m(sensorProfile("ideal"), 7);
  sim::Sensors s = varyingTruth(0);
  s.imu.gyro_radps = Vec3(-0.0, 0.0, -0.0);
  s.imu.accel_mps2.x() = -0.0;
  s.qd_radps[3] = -0.0;
  s.tau_nm[4] = -0.0;
  s.q_rad[5] = -0.0;
  s.boxes[0].state.position_m.y() = -0.0;
  SensorFrame f;
  m.measure(s, 0, f);
  EXPECT_TRUE(std::signbit(f.imu_gyro_radps.x()));
  EXPECT_FALSE(std::signbit(f.imu_gyro_radps.y()));
  EXPECT_TRUE(std::signbit(f.imu_gyro_radps.z()));
  EXPECT_TRUE(std::signbit(f.imu_accel_mps2.x()));
  EXPECT_TRUE(std::signbit(f.qd_radps[3]));
  EXPECT_TRUE(std::signbit(f.tau_est_nm[4]));
  EXPECT_TRUE(std::signbit(f.q_rad[5]));
  EXPECT_TRUE(std::signbit(f.boxes[0].position_m.y()));
}

// Only the gyro's white noise: per-sample sigma = density * sqrt(1 kHz), zero mean.
TEST(SensorModel, GyroAndAccelWhiteNoiseStatistics) {
  SensorModel m(sensorProfile("ideal", {"imu.gyro.noise_density=2.443e-4", "imu.accel.noise_density=1.716e-3"}), 3);
  SensorFrame f;
  std::vector<double> gx, gz, az;
  const sim::Sensors s = varyingTruth(0);
  for (std::uint64_t t = 0; t < 40000; ++t) {
    m.measure(s, t, f);
    gx.push_back(f.imu_gyro_radps.x() - s.imu.gyro_radps.x());
    gz.push_back(f.imu_gyro_radps.z() - s.imu.gyro_radps.z());
    az.push_back(f.imu_accel_mps2.z() - s.imu.accel_mps2.z());
  }
  const double gyro_sigma = 2.443e-4 * std::sqrt(1000.0), accel_sigma = 1.716e-3 * std::sqrt(1000.0);
  for (const auto* x : {&gx, &gz}) {
    const Stats st = statsOf(*x);
    EXPECT_NEAR(st.mean, 0.0, 4.0 * gyro_sigma / std::sqrt(40000.0));
    EXPECT_NEAR(st.sigma / gyro_sigma, 1.0, 0.03);
  }
  const Stats st = statsOf(az);
  EXPECT_NEAR(st.mean, 0.0, 4.0 * accel_sigma / std::sqrt(40000.0));
  EXPECT_NEAR(st.sigma / accel_sigma, 1.0, 0.03);
  // The encoders are untouched by IMU noise.
  EXPECT_EQ(f.qd_radps, s.qd_radps);
}

// A random walk of density K: after n ticks the bias variance is K^2 n dt (linear growth).
TEST(SensorModel, BiasRandomWalkVarianceGrowsLinearly) {
  const double k = 1e-3;
  // (perception once a second: this test is about the IMU, and 1.2 M ticks of it)
  const sim::SensorProfile p =
      sensorProfile("ideal", {"imu.gyro.bias_random_walk=1e-3", "perception.capture_rate_hz=1"});
  const sim::Sensors s = varyingTruth(0);
  std::vector<double> at500, at2000;
  for (std::uint64_t seed = 0; seed < 600; ++seed) {
    SensorModel m(p, seed);
    SensorFrame f;
    for (std::uint64_t t = 0; t < 2000; ++t) {
      m.measure(s, t, f);
      if (t == 499) at500.push_back(f.imu_gyro_radps.y() - s.imu.gyro_radps.y());
    }
    at2000.push_back(f.imu_gyro_radps.y() - s.imu.gyro_radps.y());
  }
  const double v500 = std::pow(statsOf(at500).sigma, 2), v2000 = std::pow(statsOf(at2000).sigma, 2);
  EXPECT_NEAR(v500 / (k * k * 0.5), 1.0, 0.15);
  EXPECT_NEAR(v2000 / (k * k * 2.0), 1.0, 0.15);
  EXPECT_NEAR(v2000 / v500, 4.0, 0.9);
}

TEST(SensorModel, InitialBiasIsConstantAndSaturationClips) {
  SensorModel m(sensorProfile("ideal", {"imu.gyro.initial_bias_sigma=0.01", "imu.accel.range=10.0"}), 11);
  SensorFrame f;
  sim::Sensors s = varyingTruth(0);
  m.measure(s, 0, f);
  const Vec3 bias = f.imu_gyro_radps - s.imu.gyro_radps;
  EXPECT_GT(bias.norm(), 0.0);
  EXPECT_LT(bias.norm(), 0.1);
  EXPECT_EQ(f.imu_accel_mps2.z(), 10.0);  // 9.81 + 0.2 clipped at the 10 m/s^2 range
  EXPECT_TRUE(f.imu_saturated);
  s.imu.accel_mps2 = Vec3(-30.0, 3.0, 0.0);
  m.measure(s, 1, f);
  EXPECT_NEAR((f.imu_gyro_radps - s.imu.gyro_radps - bias).norm(), 0.0, 1e-15);
  EXPECT_EQ(f.imu_accel_mps2.x(), -10.0);
  EXPECT_EQ(f.imu_accel_mps2.y(), 3.0);
  EXPECT_TRUE(f.imu_saturated);
  s.imu.accel_mps2 = Vec3(1.0, 3.0, 9.0);
  m.measure(s, 2, f);
  EXPECT_FALSE(f.imu_saturated);
}

TEST(SensorModel, SameSeedSameSequenceOtherSeedOther) {
  const sim::SensorProfile p = sensorProfile("realistic");
  SensorModel a(p, 5), b(p, 5), c(p, 6);
  SensorFrame fa, fb, fc;
  bool differs = false;
  for (std::uint64_t t = 0; t < 300; ++t) {
    const sim::Sensors s = varyingTruth(t);
    a.measure(s, t, fa);
    b.measure(s, t, fb);
    c.measure(s, t, fc);
    ASSERT_EQ(fa.imu_gyro_radps, fb.imu_gyro_radps);
    ASSERT_EQ(fa.imu_accel_mps2, fb.imu_accel_mps2);
    ASSERT_EQ(fa.qd_radps, fb.qd_radps);
    ASSERT_EQ(fa.foot_force_n, fb.foot_force_n);
    ASSERT_EQ(fa.boxes[0].position_m, fb.boxes[0].position_m);
    differs = differs || fa.imu_gyro_radps != fc.imu_gyro_radps || fa.qd_radps != fc.qd_radps;
  }
  EXPECT_TRUE(differs);
}

// Each sensor group draws from its own stream: more joint noise leaves the IMU's sequence as it was.
TEST(SensorModel, GroupsDrawFromTheirOwnStreams) {
  SensorModel a(sensorProfile("realistic"), 5);
  SensorModel b(sensorProfile("realistic", {"joints.velocity_noise_radps=0.5", "foot_force.noise_n=20",
                                            "perception.position_sigma_m=0.05"}),
                5);
  SensorFrame fa, fb;
  for (std::uint64_t t = 0; t < 300; ++t) {
    a.measure(varyingTruth(t), t, fa);
    b.measure(varyingTruth(t), t, fb);
    ASSERT_EQ(fa.imu_gyro_radps, fb.imu_gyro_radps);
    ASSERT_EQ(fa.imu_accel_mps2, fb.imu_accel_mps2);
    ASSERT_EQ(fa.tau_est_nm, fb.tau_est_nm);  // same joint stream: only the sigma of qd differs
  }
  EXPECT_NE(fa.qd_radps, fb.qd_radps);
  EXPECT_NE(fa.foot_force_n, fb.foot_force_n);
}

// The state is one value: a copy taken mid-run continues bit for bit.
TEST(SensorModel, StateCopyContinuesIdentically) {
  const sim::SensorProfile p = sensorProfile("realistic");
  SensorModel a(p, 9);
  SensorFrame fa, fb;
  for (std::uint64_t t = 0; t < 400; ++t) a.measure(varyingTruth(t), t, fa);
  SensorModel b(p, 1234);
  EXPECT_NE(b.stateHash(), a.stateHash());
  b.restore(a.state());
  EXPECT_EQ(b.stateHash(), a.stateHash());
  for (std::uint64_t t = 400; t < 800; ++t) {
    a.measure(varyingTruth(t), t, fa);
    b.measure(varyingTruth(t), t, fb);
    ASSERT_EQ(fa.imu_gyro_radps, fb.imu_gyro_radps);
    ASSERT_EQ(fa.q_rad, fb.q_rad);
    ASSERT_EQ(fa.boxes[1].capture_tick, fb.boxes[1].capture_tick);
    ASSERT_EQ(fa.boxes[1].position_m, fb.boxes[1].position_m);
  }
  EXPECT_EQ(b.stateHash(), a.stateHash());
  const std::uint64_t before = a.stateHash();
  a.measure(varyingTruth(800), 800, fa);
  EXPECT_NE(a.stateHash(), before);  // every tick moves the generators and the delay line
}

TEST(SensorModel, EncoderQuantisationStep) {
  SensorModel m(sensorProfile("ideal", {"joints.counts_per_rev=1000"}), 1);
  const double step = 2.0 * M_PI / 1000.0;
  SensorFrame f;
  for (std::uint64_t t = 0; t < 200; ++t) {
    const sim::Sensors s = varyingTruth(t * 37);
    m.measure(s, t, f);
    for (int i = 0; i < kNumLegJoints; ++i) {
      const double counts = f.q_rad[i] / step;
      EXPECT_NEAR(counts, std::round(counts), 1e-9);
      EXPECT_LE(std::abs(f.q_rad[i] - s.q_rad[i]), 0.5 * step + 1e-15);
    }
  }
}

TEST(SensorModel, VelocityAndTorqueNoise) {
  SensorModel m(sensorProfile("ideal", {"joints.velocity_noise_radps=0.05", "joints.torque_noise_nm=0.2",
                                        "joints.torque_scale=0.9"}),
                2);
  SensorFrame f;
  std::vector<double> dqd, dtau;
  const sim::Sensors s = varyingTruth(100);
  for (std::uint64_t t = 0; t < 5000; ++t) {
    m.measure(s, t, f);
    for (int i = 0; i < kNumLegJoints; ++i) {
      dqd.push_back(f.qd_radps[i] - s.qd_radps[i]);
      dtau.push_back(f.tau_est_nm[i] - 0.9 * s.tau_nm[i]);
    }
  }
  EXPECT_NEAR(statsOf(dqd).sigma / 0.05, 1.0, 0.03);
  EXPECT_NEAR(statsOf(dtau).sigma / 0.2, 1.0, 0.03);
  EXPECT_NEAR(statsOf(dtau).mean, 0.0, 0.005);
  EXPECT_EQ(f.q_rad, s.q_rad);
}

TEST(SensorModel, FootForceNoiseBiasAndInexactThreshold) {
  SensorModel m(sensorProfile("ideal", {"foot_force.noise_n=5.0", "foot_force.bias_n=3.0", "foot_force.scale=1.1",
                                        "foot_force.contact_threshold_n=20.0",
                                        "foot_force.contact_threshold_sigma_n=5.0"}),
                4);
  // The per-foot thresholds differ from the nominal and from each other.
  const auto& th = m.state().foot_threshold_n;
  EXPECT_NE(th[0], 20.0);
  EXPECT_NE(th[0], th[1]);
  SensorFrame f;
  std::vector<double> err;
  for (std::uint64_t t = 0; t < 4000; ++t) {
    const sim::Sensors s = varyingTruth(t);
    m.measure(s, t, f);
    for (int leg = 0; leg < kNumLegs; ++leg) {
      err.push_back(f.foot_force_n[leg] - (1.1 * s.foot_force_world_n[leg].z() + 3.0));
      EXPECT_EQ(f.foot_contact[leg], f.foot_force_n[leg] > th[leg]);
    }
  }
  const Stats st = statsOf(err);
  EXPECT_NEAR(st.mean, 0.0, 0.2);
  EXPECT_NEAR(st.sigma / 5.0, 1.0, 0.03);
}

// A reading of tick t is delivered at t + 1 (the first tick repeats tick 0's).
TEST(SensorModel, OneTickLatency) {
  SensorModel m(sensorProfile("ideal", {"latency_s=0.001"}), 1);
  SensorFrame f;
  m.measure(varyingTruth(0), 0, f);
  EXPECT_EQ(f.q_rad, varyingTruth(0).q_rad);
  for (std::uint64_t t = 1; t < 50; ++t) {
    m.measure(varyingTruth(t), t, f);
    EXPECT_EQ(f.tick, t);
    EXPECT_EQ(f.q_rad, varyingTruth(t - 1).q_rad);
    EXPECT_EQ(f.imu_gyro_radps, varyingTruth(t - 1).imu.gyro_radps);
    EXPECT_EQ(f.foot_force_n[0], varyingTruth(t - 1).foot_force_world_n[0].z());
  }
  SensorModel m3(sensorProfile("ideal", {"latency_s=0.003"}), 1);
  for (std::uint64_t t = 0; t < 20; ++t) m3.measure(varyingTruth(t), t, f);
  EXPECT_EQ(f.qd_radps, varyingTruth(16).qd_radps);
}

TEST(SensorModel, ImuDropoutWindowHoldsTheLastSample) {
  SensorModel m(sensorProfile("ideal", {"faults.imu_dropout.start_s=0.1", "faults.imu_dropout.duration_s=0.05"}), 1);
  SensorFrame f;
  for (std::uint64_t t = 0; t < 200; ++t) {
    m.measure(varyingTruth(t), t, f);
    const bool in_window = t >= 100 && t < 150;
    EXPECT_EQ(f.imu_valid, !in_window) << t;
    const std::uint64_t source = in_window ? 99 : t;
    EXPECT_EQ(f.imu_gyro_radps, varyingTruth(source).imu.gyro_radps) << t;
    EXPECT_EQ(f.q_rad, varyingTruth(t).q_rad);  // the encoders go on
  }
}

TEST(SensorModel, AttitudeEstimateDriftsInYaw) {
  SensorModel m(sensorProfile("ideal", {"imu.yaw_drift_radps=0.01"}), 1);
  SensorFrame f;
  const sim::Sensors s = varyingTruth(0);
  for (std::uint64_t t = 0; t < 1000; ++t) m.measure(s, t, f);
  const Quat err = f.imu_orientation * s.imu.orientation.conjugate();
  const Eigen::AngleAxisd aa(err);
  EXPECT_NEAR(aa.angle(), 0.01, 1e-9);
  EXPECT_NEAR(std::abs(aa.axis().z()), 1.0, 1e-9);
}

}  // namespace
}  // namespace locoman

namespace locoman {
namespace {

// Counts the scalars a visit function names (each field of the frame once).
struct CountingVisitor final : FieldVisitor {
  int n = 0;
  void field(FieldName, bool&) override { ++n; }
  void field(FieldName, std::uint8_t&) override { ++n; }
  void field(FieldName, std::int32_t&) override { ++n; }
  void field(FieldName, std::uint32_t&) override { ++n; }
  void field(FieldName, std::uint64_t&) override { ++n; }
  void field(FieldName, double&) override { ++n; }
  std::size_t listSize(FieldName, std::size_t size, std::size_t) override { return size; }
};

TEST(SensorFrame, VisitNamesEveryField) {
  sim::SensorFrame f;
  CountingVisitor c;
  visit(c, f);
  // tick, IMU (4 + 3 + 3 + 2 flags), 3 x 12 joints, 4 forces + 4 flags, gripper,
  // 8 boxes x (2 flags, tick, 3, 4, 2 sigmas), door (2 flags, tick, 3 angles, sigma).
  EXPECT_EQ(c.n, 1 + 12 + 36 + 8 + 1 + kMaxBoxes * 12 + 7);
}

}  // namespace
}  // namespace locoman
