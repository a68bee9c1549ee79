// Both estimators fed from the ODE simulator's sensors (IMU, encoders, foot
// forces, through the sensor profiles `ideal` and `realistic`; the gait
// schedule of the walking controller) while the robot, under
// the ground-truth controller, trots forward at 0.5 m/s: the errors against
// the simulator's truth. A short run asserts behaviour; the disabled
// DISABLED_MeasuresTheIssueFigures (--gtest_also_run_disabled_tests) runs the
// 20 s trot of docs/estimation.md and prints its table.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "locoman/core/rotation.hpp"
#include "locoman/estimation/state_estimator.hpp"
#include "locoman/runtime/cycle_loop.hpp"
#include "locoman/runtime/walk_controller.hpp"
#include "sim/scenario.hpp"
#include "sim/sensors/sensor_model.hpp"
#include "sim/sensors/sensor_profile.hpp"

namespace locoman {
namespace {

/// Error statistics of one estimator against the truth, over a window.
struct Figures {
  double sum_vh2 = 0.0, sum_vz2 = 0.0, sum_roll2 = 0.0, sum_pitch2 = 0.0, sum_z2 = 0.0, max_z = 0.0;
  long n = 0;
  Vec3 pos_err_start = Vec3::Zero(), pos_err_end = Vec3::Zero();
  double yaw_err_start = 0.0, yaw_err_end = 0.0;
  Vec3 truth_start = Vec3::Zero(), truth_end = Vec3::Zero();
  double distance_m = 0.0;
  Vec3 last_truth = Vec3::Zero();
  bool valid_throughout = true;
  double velRmsH() const { return std::sqrt(sum_vh2 / n); }
  double velRmsZ() const { return std::sqrt(sum_vz2 / n); }
  double rollRms() const { return std::sqrt(sum_roll2 / n); }
  double pitchRms() const { return std::sqrt(sum_pitch2 / n); }
  double heightRms() const { return std::sqrt(sum_z2 / n); }
  double driftPercent() const {
    const Vec3 d = pos_err_end - pos_err_start;
    return 100.0 * std::hypot(d.x(), d.y()) / distance_m;
  }
  double yawDriftPer10s() const { return std::abs(wrapAngle(yaw_err_end - yaw_err_start)) * 10000.0 / n; }
};

/// Runs both estimators beside the controller, from the simulator's sensors.
class EstimatorsBeside : public CycleObserver {
 public:
  /// `profile`: the sensor profile (config/sensors/NAME.yaml) the readings go through, seed 1.
  EstimatorsBeside(sim::Scenario& s, std::uint64_t from_tick, const std::string& profile)
      : scenario_(s),
        from_tick_(from_tick),
        sensors_(sim::loadSensorProfile(sim::sensorProfilePath(profile)), 1),
        lkf_(config(EstimatorFilter::kLinearKf), s.model()),
        iekf_(config(EstimatorFilter::kInvariantEkf), s.model()) {}
  static EstimationConfig config(EstimatorFilter f) {
    EstimationConfig c = loadEstimationConfig("config/controller/estimation.yaml");
    c.filter = f;
    return c;
  }
  void onCycle(const CycleInput& in, const SimTruth&, const CycleOutput&) override {
    const sim::Sensors& s = scenario_.world().sensors();
    const GaitScheduler& gait = scenario_.walkController()->gait();
    sensors_.measure(s, in.tick, frame_);
    EstimatorInput e;
    e.tick = in.tick;
    e.dt_s = kTickSeconds;
    e.imu_orientation = frame_.imu_orientation;
    e.gyro_radps = frame_.imu_gyro_radps;
    e.accel_mps2 = frame_.imu_accel_mps2;
    e.imu_valid = frame_.imu_valid && !frame_.imu_saturated;
    e.q_rad = frame_.q_rad;
    e.qd_radps = frame_.qd_radps;
    for (int leg = 0; leg < kNumLegs; ++leg) {
      e.foot_force_n[leg] = frame_.foot_force_n[leg];
      e.scheduled_contact[leg] = gait.inStance(leg);
      e.stance_phase[leg] = gait.inStance(leg) ? gait.leg(leg).phase : 0.0;
    }
    if (!started_) {
      lkf_.reset(e, s.base.position_m);
      iekf_.reset(e, s.base.position_m);
      started_ = true;
    } else {
      lkf_.update(e);
      iekf_.update(e);
    }
    if (in.tick < from_tick_) return;
    for (int k = 0; k < 2; ++k) accumulate(k == 0 ? lkf_ : iekf_, s, k == 0 ? lkf_figures : iekf_figures, in.tick);
    for (int leg = 0; leg < kNumLegs; ++leg) {
      contact_agree_lkf += lkf_.contact()[leg] == s.foot_contact[leg] ? 1 : 0;
      ++contact_total;
    }
  }
  Figures lkf_figures, iekf_figures;
  long contact_agree_lkf = 0, contact_total = 0;

 private:
  void accumulate(const StateEstimator& est, const sim::Sensors& s, Figures& f, std::uint64_t tick) {
    const BaseStateEstimate& b = est.estimate();
    const Vec3 dv = b.velocity_mps - s.base.velocity_mps;
    const Vec3 dp = b.position_m - s.base.position_m;
    const double dyaw = wrapAngle(b.rpy_rad.z() - s.base_rpy_rad.z());
    if (f.n == 0) {
      f.pos_err_start = dp;
      f.yaw_err_start = dyaw;
      f.last_truth = s.base.position_m;
    }
    f.sum_vh2 += dv.head<2>().squaredNorm();
    f.sum_vz2 += dv.z() * dv.z();
    f.sum_roll2 += std::pow(wrapAngle(b.rpy_rad.x() - s.base_rpy_rad.x()), 2);
    f.sum_pitch2 += std::pow(b.rpy_rad.y() - s.base_rpy_rad.y(), 2);
    f.sum_z2 += dp.z() * dp.z();
    f.max_z = std::max(f.max_z, std::abs(dp.z()));
    f.distance_m += (s.base.position_m - f.last_truth).head<2>().norm();
    f.last_truth = s.base.position_m;
    f.pos_err_end = dp;
    f.yaw_err_end = dyaw;
    f.valid_throughout = f.valid_throughout && b.valid;
    ++f.n;
  }
  sim::Scenario& scenario_;
  std::uint64_t from_tick_;
  sim::SensorModel sensors_;
  sim::SensorFrame frame_;
  StateEstimator lkf_, iekf_;
  bool started_ = false;
};

struct TrotRun {
  std::unique_ptr<sim::Scenario> scenario;
  std::unique_ptr<EstimatorsBeside> est, realistic;
  explicit TrotRun(double seconds) {
    sim::ScenarioDescription d;
    d.controller = sim::ScenarioController::kWalk;
    d.walking_gait = GaitType::kTrot;
    d.command.vx_mps = 0.5;
    d.start = sim::ScenarioStart::kNominalStance;
    scenario = std::make_unique<sim::Scenario>(d);
    WalkController* walk = scenario->walkController();
    const std::uint64_t from = walk->walkStartTick() + 1000;  // the command ramp is over
    est = std::make_unique<EstimatorsBeside>(*scenario, from, "ideal");
    realistic = std::make_unique<EstimatorsBeside>(*scenario, from, "realistic");
    scenario->loop().addObserver(est.get());
    scenario->loop().addObserver(realistic.get());
    EXPECT_TRUE(scenario->runTicks(from + static_cast<std::uint64_t>(seconds * 1000.0)));
  }
};

void print(const char* name, const Figures& f) {
  std::printf("| %-24s | %.4f | %.4f | %.4f | %.4f | %.4f (max %.4f) | %.2f %% of %.2f m | %.4f | %s |\n", name,
              f.velRmsH(), f.velRmsZ(), f.rollRms(), f.pitchRms(), f.heightRms(), f.max_z, f.driftPercent(),
              f.distance_m, f.yawDriftPer10s(), f.valid_throughout ? "yes" : "NO");
}

void printTable(const EstimatorsBeside& e, const EstimatorsBeside& r) {
  std::printf("| sensors, filter | vel RMS xy (m/s) | vel RMS z (m/s) | roll RMS (rad) | pitch RMS (rad) | height RMS (m) | "
              "horizontal drift | yaw drift per 10 s (rad) | valid |\n");
  print("ideal, linear_kf", e.lkf_figures);
  print("ideal, invariant_ekf", e.iekf_figures);
  print("realistic, linear_kf", r.lkf_figures);
  print("realistic, invariant_ekf", r.iekf_figures);
  std::printf("contact decisions agreeing with the simulator's contact flags: ideal %.2f %%, realistic %.2f %%\n",
              100.0 * static_cast<double>(e.contact_agree_lkf) / static_cast<double>(e.contact_total),
              100.0 * static_cast<double>(r.contact_agree_lkf) / static_cast<double>(r.contact_total));
}

TEST(EstimationSim, BothFiltersTrackAFiveSecondTrot) {
  TrotRun run(5.0);
  printTable(*run.est, *run.realistic);
  for (const Figures* f : {&run.est->lkf_figures, &run.est->iekf_figures, &run.realistic->lkf_figures,
                           &run.realistic->iekf_figures}) {
    EXPECT_TRUE(f->valid_throughout);
    EXPECT_GT(f->distance_m, 2.0);
    EXPECT_LT(f->velRmsH(), 0.1);
    EXPECT_LT(f->velRmsZ(), 0.05);
    EXPECT_LT(f->heightRms(), 0.02);
    EXPECT_LT(f->driftPercent(), 10.0);
  }
  EXPECT_LT(run.est->iekf_figures.rollRms(), 0.02);
  EXPECT_LT(run.est->iekf_figures.pitchRms(), 0.02);
  EXPECT_LT(run.realistic->iekf_figures.rollRms(), 0.02);
  EXPECT_LT(run.realistic->iekf_figures.pitchRms(), 0.02);
  // The default filter beats the Cheetah-style reference on velocity and drift (docs/estimation.md).
  EXPECT_LT(run.realistic->iekf_figures.velRmsH(), run.realistic->lkf_figures.velRmsH());
  EXPECT_LT(run.realistic->iekf_figures.driftPercent(), run.realistic->lkf_figures.driftPercent());
  EXPECT_EQ(EstimatorsBeside::config(EstimatorFilter::kInvariantEkf).filter,
            loadEstimationConfig("config/controller/estimation.yaml").filter);
}

TEST(EstimationSim, DISABLED_MeasuresTheIssueFigures) {
  TrotRun run(20.0);
  printTable(*run.est, *run.realistic);
}

}  // namespace
}  // namespace locoman
