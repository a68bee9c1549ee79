// The estimator as part of the controller's state: the config loads (and
// bad keys name file:line:key), the contact estimator's hysteresis and trust,
// a copy of the state resumes bit for bit, every field is visited, and
// update() allocates nothing.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "locoman/core/error.hpp"
#include "locoman/estimation/state_estimator.hpp"
#include "support/alloc_counter.hpp"
#include "support/estimation_synthetic.hpp"

namespace locoman {
namespace {

TEST(EstimationConfig, LoadsTheShippedFile) {
  const EstimationConfig c = loadEstimationConfig("config/controller/estimation.yaml");
  EXPECT_EQ(c.filter, EstimatorFilter::kInvariantEkf);
  EXPECT_LT(c.contact.force_off_n, c.contact.force_on_n);
  const EstimationConfig l = loadEstimationConfig("config/controller/estimation.yaml", {{"filter", "linear_kf"}});
  EXPECT_EQ(l.filter, EstimatorFilter::kLinearKf);
}

TEST(EstimationConfig, ErrorsNameFileLineAndKey) {
  std::string text;
  {
    std::ifstream in("config/controller/estimation.yaml");
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  const auto expectError = [&](const std::string& from, const std::string& to, const std::string& want) {
    std::string t = text;
    const auto at = t.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    t.replace(at, from.size(), to);
    try {
      loadEstimationConfigFromString(t, "est.yaml");
      ADD_FAILURE() << "no error for " << to;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
    }
  };
  const std::string filter_line =
      std::to_string(1 + std::count(text.begin(), text.begin() + static_cast<long>(text.find("\nfilter:") + 1), '\n'));
  expectError("filter: invariant_ekf", "filter: kalman", "est.yaml:" + filter_line + ": key 'filter'");
  expectError("force_off_n: 15.0", "force_off_n: 45.0", "key 'contact.force_off_n'");
  expectError("gate_chi2: 16.27", "gate_chi: 16.27", "gate_chi");
}

TEST(ContactEstimator, HysteresisScheduleAndTrust) {
  ContactEstimatorConfig c;
  c.force_on_n = 30.0;
  c.force_off_n = 15.0;
  c.phase_trust_window = 0.2;
  c.min_trust = 0.1;
  const ContactEstimator est(c);
  ContactState s;
  EstimatorInput in;
  in.scheduled_contact.fill(true);
  in.stance_phase.fill(0.5);
  in.foot_force_n = {0.0, 20.0, 40.0, 40.0};
  est.reset(s, in);  // reset: above the lower threshold counts
  EXPECT_FALSE(s.contact[0]);
  EXPECT_TRUE(s.contact[1]);
  in.foot_force_n = {20.0, 10.0, 20.0, 40.0};
  in.scheduled_contact[3] = false;  // force without schedule: no contact
  est.update(s, in);
  EXPECT_FALSE(s.contact[0]) << "20 N does not reach the upper threshold";
  EXPECT_FALSE(s.contact[1]) << "10 N falls below the lower one";
  EXPECT_TRUE(s.contact[2]) << "20 N stays above the lower one";
  EXPECT_FALSE(s.contact[3]);
  EXPECT_DOUBLE_EQ(s.trust[2], 1.0);
  in.foot_force_n = {31.0, 31.0, 31.0, 31.0};
  in.scheduled_contact.fill(true);
  in.stance_phase = {0.0, 0.1, 0.95, 0.5};
  est.update(s, in);
  for (int leg = 0; leg < kNumLegs; ++leg) EXPECT_TRUE(s.contact[leg]) << leg;
  EXPECT_TRUE(s.touchdown[0]);
  EXPECT_FALSE(s.touchdown[2]);
  EXPECT_DOUBLE_EQ(s.trust[0], 0.1);
  EXPECT_NEAR(s.trust[1], 0.5, 1e-12);
  EXPECT_NEAR(s.trust[2], 0.25, 1e-12);
  EXPECT_DOUBLE_EQ(s.trust[3], 1.0);
}

// Counts and saves every double of a record.
class Collect : public FieldVisitor {
 public:
  void field(FieldName, bool& x) override { bytes(&x, sizeof x); }
  void field(FieldName, std::uint8_t& x) override { bytes(&x, sizeof x); }
  void field(FieldName, std::int32_t& x) override { bytes(&x, sizeof x); }
  void field(FieldName, std::uint32_t& x) override { bytes(&x, sizeof x); }
  void field(FieldName, std::uint64_t& x) override { bytes(&x, sizeof x); }
  void field(FieldName, double& x) override { bytes(&x, sizeof x); }
  std::size_t listSize(FieldName, std::size_t size, std::size_t) override { return size; }
  std::vector<unsigned char> data;
  int count = 0;

 private:
  void bytes(const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    data.insert(data.end(), c, c + n);
    ++count;
  }
};

std::vector<unsigned char> image(const EstimatorState& s) {
  Collect c;
  visit(c, asMutable(s));
  return c.data;
}

class EstimationState : public ::testing::TestWithParam<EstimatorFilter> {};

TEST_P(EstimationState, ACopyResumesBitForBit) {
  test::SyntheticRobot robot;
  robot.trot = true;
  robot.velocity_mps = Vec3(0.4, 0.0, 0.0);
  robot.start();
  StateEstimator a(test::estimationConfig(GetParam()), robot.model);
  a.reset(robot.readings());
  for (int i = 0; i < 700; ++i) a.update(robot.step());
  StateEstimator b = a;  // a snapshot
  StateEstimator c(test::estimationConfig(GetParam()), robot.model);
  c.setState(a.state());
  for (int i = 0; i < 700; ++i) {
    const EstimatorInput in = robot.step();
    a.update(in);
    b.update(in);
    c.update(in);
  }
  EXPECT_EQ(image(a.state()), image(b.state()));
  EXPECT_EQ(image(a.state()), image(c.state()));
  Collect n;
  visit(n, asMutable(a.state()));
  EXPECT_GT(n.count, 18 * 18 + 27 * 27) << "both filters' state and covariance are visited";
}

TEST_P(EstimationState, UpdateAllocatesNothing) {
  test::SyntheticRobot robot;
  robot.trot = true;
  robot.velocity_mps = Vec3(0.4, 0.0, 0.0);
  robot.start();
  StateEstimator est(test::estimationConfig(GetParam()), robot.model);
  est.reset(robot.readings());
  std::vector<EstimatorInput> inputs;
  for (int i = 0; i < 1000; ++i) inputs.push_back(robot.step());
  const long before = test::allocationCount();
  for (const EstimatorInput& in : inputs) est.update(in);
  EXPECT_EQ(test::allocationCount() - before, 0);
  EXPECT_TRUE(est.estimate().valid);
}

std::string filterName(const ::testing::TestParamInfo<EstimatorFilter>& info) {
  return enumNames(info.param).nameOr(static_cast<int>(info.param), "unknown");
}
INSTANTIATE_TEST_SUITE_P(BothFilters, EstimationState,
                         ::testing::Values(EstimatorFilter::kInvariantEkf, EstimatorFilter::kLinearKf), filterName);

}  // namespace
}  // namespace locoman
