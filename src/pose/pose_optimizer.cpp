#include "locoman/pose/pose_optimizer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>

#include <IpIpoptApplication.hpp>
#include <IpJournalist.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include "locoman/core/error.hpp"
#include "locoman/pose/kkt_block_ldlt.hpp"

namespace locoman {

using Ipopt::Index;
using Ipopt::Number;

namespace {
const char* const kPoseStatusNames[] = {"not_solved", "optimal", "acceptable", "iteration_limit", "failed"};
}  // namespace

EnumNames enumNames(PoseStatus) { return enumNamesOf<PoseStatus::kFailed>(kPoseStatusNames); }

const char* poseStatusName(PoseStatus s) { return enumNames(s).nameOr(static_cast<int>(s), "unknown"); }

namespace {

constexpr int kMaxVars = kPoseMaxKnots * kPoseVarsPerKnot;
constexpr int kMaxRows = kPoseMaxKnots * kPoseMaxRowsPerKnot;

/// Knots [first, first + count) of the pose NLP as one block-diagonal TNLP.
class PoseTnlp : public Ipopt::TNLP {
 public:
  struct Result {
    std::array<double, kMaxVars> x{}, z_l{}, z_u{};
    std::array<double, kMaxRows> lambda{};
    bool finalized = false;
  };

  PoseTnlp(const PoseNlp& nlp, const PoseOptimizer::State& state) : nlp_(nlp), state_(state) {}

  void configure(int first, int count, bool warm, PoseOptimizer::IterationHook hook, void* ctx) {
    first_ = first;
    count_ = count;
    warm_ = warm;
    hook_ = hook;
    hook_ctx_ = ctx;
    last_iteration_ = -1;
    result_.finalized = false;
  }
  const Result& result() const { return result_; }
  /// An explicit start point (derivative check); nullptr = warm / initial guess.
  void setStartPoint(const double* x) { start_ = x; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = count_ * kPoseVarsPerKnot;
    m = count_ * nlp_.rowsPerKnot();
    nnz_jac_g = count_ * nlp_.jacobianNonzerosPerKnot();
    nnz_h_lag = count_ * kPoseHessianPerKnot;
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index, Number* x_l, Number* x_u, Index, Number* g_l, Number* g_u) override {
    const int rows = nlp_.rowsPerKnot();
    for (int j = 0; j < count_; ++j)
      nlp_.bounds(first_ + j, x_l + j * kPoseVarsPerKnot, x_u + j * kPoseVarsPerKnot, g_l + j * rows, g_u + j * rows);
    return true;
  }

  bool get_starting_point(Index, bool init_x, Number* x, bool init_z, Number* z_l, Number* z_u, Index,
                          bool init_lambda, Number* lambda) override {
    const int rows = nlp_.rowsPerKnot();
    if ((init_z || init_lambda) && !warm_) return false;
    for (int j = 0; j < count_; ++j) {
      const int k = first_ + j;
      const PoseOptimizer::KnotWarmStart& w = state_.warm[k];
      double* xk = x + j * kPoseVarsPerKnot;
      if (init_x) {
        if (start_ != nullptr)
          std::copy(start_ + j * kPoseVarsPerKnot, start_ + (j + 1) * kPoseVarsPerKnot, xk);
        else if (warm_)
          std::copy(w.x.begin(), w.x.end(), xk);
        else
          nlp_.initialGuess(k, xk);
      }
      if (init_z) {
        std::copy(w.z_l.begin(), w.z_l.end(), z_l + j * kPoseVarsPerKnot);
        std::copy(w.z_u.begin(), w.z_u.end(), z_u + j * kPoseVarsPerKnot);
      }
      if (init_lambda) std::copy(w.lambda.begin(), w.lambda.begin() + rows, lambda + j * rows);
    }
    return true;
  }

  bool eval_f(Index, const Number* x, bool new_x, Number& obj) override {
    if (new_x) callHook(PoseHookPoint::kTrialPoint);
    obj = 0.0;
    for (int j = 0; j < count_; ++j) obj += nlp_.cost(first_ + j, x + j * kPoseVarsPerKnot);
    return std::isfinite(obj);
  }
  bool eval_grad_f(Index, const Number* x, bool new_x, Number* grad) override {
    if (new_x) callHook(PoseHookPoint::kTrialPoint);
    for (int j = 0; j < count_; ++j)
      nlp_.gradient(first_ + j, x + j * kPoseVarsPerKnot, grad + j * kPoseVarsPerKnot);
    return true;
  }
  bool eval_g(Index, const Number* x, bool new_x, Index, Number* g) override {
    if (new_x) callHook(PoseHookPoint::kTrialPoint);
    const int rows = nlp_.rowsPerKnot();
    for (int j = 0; j < count_; ++j) nlp_.constraints(first_ + j, x + j * kPoseVarsPerKnot, g + j * rows);
    return true;
  }
  bool eval_jac_g(Index, const Number* x, bool new_x, Index, Index, Index* iRow, Index* jCol, Number* values) override {
    if (new_x && values != nullptr) callHook(PoseHookPoint::kTrialPoint);
    const int nnz = nlp_.jacobianNonzerosPerKnot(), rows = nlp_.rowsPerKnot();
    if (values == nullptr) {
      int r[kPoseMaxJacobianPerKnot], c[kPoseMaxJacobianPerKnot];
      nlp_.jacobianPattern(r, c);
      for (int j = 0; j < count_; ++j)
        for (int i = 0; i < nnz; ++i) {
          iRow[j * nnz + i] = j * rows + r[i];
          jCol[j * nnz + i] = j * kPoseVarsPerKnot + c[i];
        }
    } else {
      for (int j = 0; j < count_; ++j) nlp_.jacobianValues(first_ + j, x + j * kPoseVarsPerKnot, values + j * nnz);
    }
    return true;
  }
  bool eval_h(Index, const Number* x, bool, Number obj_factor, Index, const Number* lambda, bool, Index, Index* iRow,
              Index* jCol, Number* values) override {
    const int rows = nlp_.rowsPerKnot();
    if (values != nullptr) callHook(PoseHookPoint::kHessian);
    if (values == nullptr) {
      int r[kPoseHessianPerKnot], c[kPoseHessianPerKnot];
      PoseNlp::hessianPattern(r, c);
      for (int j = 0; j < count_; ++j)
        for (int i = 0; i < kPoseHessianPerKnot; ++i) {
          iRow[j * kPoseHessianPerKnot + i] = j * kPoseVarsPerKnot + r[i];
          jCol[j * kPoseHessianPerKnot + i] = j * kPoseVarsPerKnot + c[i];
        }
    } else {
      for (int j = 0; j < count_; ++j)
        nlp_.hessianValues(first_ + j, x + j * kPoseVarsPerKnot, obj_factor, lambda + j * rows,
                           values + j * kPoseHessianPerKnot);
    }
    return true;
  }

  void callHook(PoseHookPoint point) {
    if (hook_ == nullptr) return;
    PoseIterationInfo info;
    info.point = point;
    info.first_knot = first_;
    info.num_knots = count_;
    info.iteration = last_iteration_ + 1;  // the iteration in progress
    hook_(hook_ctx_, info);
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_l, const Number* z_u, Index m,
                         const Number*, const Number* lambda, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    std::copy(x, x + n, result_.x.begin());
    std::copy(z_l, z_l + n, result_.z_l.begin());
    std::copy(z_u, z_u + n, result_.z_u.begin());
    std::copy(lambda, lambda + m, result_.lambda.begin());
    result_.finalized = true;
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number, Number, Number, Number, Number, Number, Number,
                             Number, Index, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    last_iteration_ = iter;
    if (hook_ != nullptr) {
      PoseIterationInfo info;
      info.point = PoseHookPoint::kIterationEnd;
      info.first_knot = first_;
      info.num_knots = count_;
      info.iteration = iter;
      hook_(hook_ctx_, info);
    }
    return true;
  }

 private:
  const PoseNlp& nlp_;
  const PoseOptimizer::State& state_;
  int first_ = 0, count_ = 1;
  bool warm_ = false;
  int last_iteration_ = -1;
  const double* start_ = nullptr;
  PoseOptimizer::IterationHook hook_ = nullptr;
  void* hook_ctx_ = nullptr;
  Result result_;
};

/// Collects Ipopt's journal output in a string (derivative checker report).
class StringJournal : public Ipopt::Journal {
 public:
  StringJournal(std::string* out, Ipopt::EJournalLevel level) : Ipopt::Journal("pose_capture", level), out_(out) {}

 protected:
  void PrintImpl(Ipopt::EJournalCategory, Ipopt::EJournalLevel, const char* str) override { *out_ += str; }
  void PrintfImpl(Ipopt::EJournalCategory, Ipopt::EJournalLevel, const char* fmt, va_list ap) override {
    char buf[2048];
    std::vsnprintf(buf, sizeof buf, fmt, ap);
    *out_ += buf;
  }
  void FlushBufferImpl() override {}

 private:
  std::string* out_;
};

void setCommonOptions(Ipopt::OptionsList& o, const PoseSolverConfig& s) {
  o.SetIntegerValue("print_level", 0);
  o.SetStringValue("sb", "yes");
  o.SetStringValue("print_timing_statistics", "no");
  o.SetIntegerValue("max_iter", s.max_iterations);
  o.SetNumericValue("tol", s.tolerance);
  o.SetNumericValue("constr_viol_tol", s.constraint_tolerance);
  o.SetNumericValue("acceptable_tol", s.acceptable_tolerance);
  if (s.linear_solver == PoseLinearSolver::kBlockLdlt) {
    // Ipopt 3.11's one hook for another linear solver is its MA27 slot (kkt_block_ldlt.hpp).
    kkt::registerKktSolverWithIpopt();
    o.SetStringValue("linear_solver", "ma27");
    o.SetStringValue("linear_system_scaling", "none");
  } else {
    o.SetStringValue("linear_solver", "mumps");
  }
  o.SetStringValue("hessian_approximation", "exact");
}

PoseStatus mapStatus(Ipopt::ApplicationReturnStatus st) {
  switch (st) {
    case Ipopt::Solve_Succeeded: return PoseStatus::kOptimal;
    case Ipopt::Solved_To_Acceptable_Level: return PoseStatus::kAcceptable;
    case Ipopt::Maximum_Iterations_Exceeded: return PoseStatus::kIterationLimit;
    default: return PoseStatus::kFailed;
  }
}

int statusRank(PoseStatus s) {
  switch (s) {
    case PoseStatus::kOptimal: return 0;
    case PoseStatus::kAcceptable: return 1;
    case PoseStatus::kIterationLimit: return 2;
    case PoseStatus::kFailed: return 3;
    case PoseStatus::kNotSolved: return 4;
  }
  return 4;
}

}  // namespace

struct PoseOptimizer::Impl {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  Ipopt::SmartPtr<PoseTnlp> tnlp;
  // Structure of the NLP the application last optimised (ReOptimizeTNLP needs the same).
  bool app_ready = false;
  int app_count = -1, app_rows = -1;
};

PoseOptimizer::PoseOptimizer(const RobotModel& model, const PoseConfig& config)
    : config_(config), nlp_(new PoseNlp(model, config)), impl_(new Impl) {
  impl_->app = IpoptApplicationFactory();
  setCommonOptions(*impl_->app->Options(), config_.solver);
  if (impl_->app->Initialize() != Ipopt::Solve_Succeeded) throw Error("PoseOptimizer: Ipopt initialisation failed");
  impl_->tnlp = new PoseTnlp(*nlp_, state_);
}

PoseOptimizer::~PoseOptimizer() = default;

void PoseOptimizer::setPreset(PosePreset preset) {
  config_.preset = preset;
  setWeights(config_.presets[static_cast<int>(preset)]);
}

void PoseOptimizer::setWeights(const PoseWeights& w) {
  config_.weights = w;
  nlp_->setWeights(w);
}

const PoseWeights& PoseOptimizer::weights() const { return nlp_->weights(); }

void PoseOptimizer::resetWarmStart() {
  for (auto& w : state_.warm) w.valid = false;
  state_.warm_rows = -1;
}

const PosePlan& PoseOptimizer::solve(const PoseInput& in) {
  nlp_->setInput(in);  // validates (throws on malformed input)
  const int N = in.num_knots;
  const int rows = nlp_->rowsPerKnot();
  if (state_.warm_rows != rows) resetWarmStart();  // duals of another row layout are meaningless
  PosePlan& plan = state_.plan;
  plan.num_knots = N;
  plan.status = PoseStatus::kOptimal;
  plan.iterations = 0;
  plan.solves = 0;
  plan.max_violation = 0.0;
  auto warmFor = [&](int first, int count) {
    if (!config_.solver.warm_start) return false;
    for (int k = first; k < first + count; ++k)
      if (!state_.warm[k].valid) return false;
    return true;
  };
  if (config_.solver.mode == PoseSolveMode::kStacked) {
    solveRange(0, N, warmFor(0, N));
  } else {
    for (int k = 0; k < N; ++k) {
      if (k > 0 && hook_ != nullptr) {
        PoseIterationInfo info;
        info.first_knot = k;
        info.num_knots = 1;
        info.point = PoseHookPoint::kBetweenSolves;
        info.iteration = -1;
        info.between_solves = true;
        hook_(hook_context_, info);
      }
      solveRange(k, 1, warmFor(k, 1));
    }
  }
  state_.warm_rows = rows;
  ++state_.cycles;
  return plan;
}

void PoseOptimizer::solveRange(int first, int count, bool warm) {
  Impl& I = *impl_;
  Ipopt::OptionsList& o = *I.app->Options();
  const PoseSolverConfig& s = config_.solver;
  if (warm) {
    o.SetStringValue("warm_start_init_point", "yes");
    o.SetNumericValue("mu_init", s.warm_mu_init);
    o.SetNumericValue("warm_start_bound_push", s.warm_bound_push);
    o.SetNumericValue("warm_start_bound_frac", s.warm_bound_push);
    o.SetNumericValue("warm_start_slack_bound_push", s.warm_bound_push);
    o.SetNumericValue("warm_start_slack_bound_frac", s.warm_bound_push);
    o.SetNumericValue("warm_start_mult_bound_push", s.warm_bound_push);
  } else {
    o.SetStringValue("warm_start_init_point", "no");
    o.SetNumericValue("mu_init", 0.1);  // Ipopt's default
  }
  I.tnlp->configure(first, count, warm, hook_, hook_context_);
  const int rows = nlp_->rowsPerKnot();
  const Ipopt::SmartPtr<Ipopt::TNLP> t = Ipopt::GetRawPtr(I.tnlp);
  Ipopt::ApplicationReturnStatus st;
  if (I.app_ready && I.app_count == count && I.app_rows == rows) {
    st = I.app->ReOptimizeTNLP(t);
  } else {
    st = I.app->OptimizeTNLP(t);
    I.app_ready = true;
    I.app_count = count;
    I.app_rows = rows;
  }
  int iterations = 0;
  if (Ipopt::IsValid(I.app->Statistics())) iterations = I.app->Statistics()->IterationCount();
  PoseStatus status = mapStatus(st);
  if (!I.tnlp->result().finalized) status = PoseStatus::kFailed;
  commitKnots(first, count, status, iterations);
}

void PoseOptimizer::commitKnots(int first, int count, PoseStatus status, int iterations) {
  const PoseTnlp::Result& r = impl_->tnlp->result();
  const int rows = nlp_->rowsPerKnot();
  PosePlan& plan = state_.plan;
  plan.iterations += iterations;
  ++plan.solves;
  for (int j = 0; j < count; ++j) {
    const int k = first + j;
    const double* x = r.x.data() + j * kPoseVarsPerKnot;
    PoseStatus ks = status;
    double viol = 0.0;
    if (poseStatusGood(ks) && r.finalized) {
      viol = nlp_->violation(k, x);
      if (!(viol <= config_.solver.accept_violation)) ks = PoseStatus::kFailed;
    }
    PoseReference ref;
    if (poseStatusGood(ks)) {
      ref = nlp_->reference(k, x);
      ref.valid = true;
      ref.fresh = true;
      state_.last_good[k] = ref;
      KnotWarmStart& w = state_.warm[k];
      std::copy(x, x + kPoseVarsPerKnot, w.x.begin());
      std::copy(r.z_l.begin() + j * kPoseVarsPerKnot, r.z_l.begin() + (j + 1) * kPoseVarsPerKnot, w.z_l.begin());
      std::copy(r.z_u.begin() + j * kPoseVarsPerKnot, r.z_u.begin() + (j + 1) * kPoseVarsPerKnot, w.z_u.begin());
      std::copy(r.lambda.begin() + j * rows, r.lambda.begin() + (j + 1) * rows, w.lambda.begin());
      w.valid = true;
    } else if (state_.last_good[k].valid) {
      ref = state_.last_good[k];
      ref.fresh = false;
      viol = 0.0;
    } else {
      double x0[kPoseVarsPerKnot];
      nlp_->initialGuess(k, x0);
      ref = nlp_->reference(k, x0);
      ref.valid = false;
      ref.fresh = false;
      viol = 0.0;
    }
    ref.status = ks;
    ref.iterations = iterations;
    plan.knots[k] = ref;
    plan.max_violation = std::max(plan.max_violation, viol);
    if (statusRank(ks) > statusRank(plan.status)) plan.status = ks;
  }
}

std::string PoseOptimizer::derivativeCheck(const PoseInput& in, const double* x) {
  nlp_->setInput(in);
  std::string report;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  setCommonOptions(*app->Options(), config_.solver);
  app->Options()->SetStringValue("derivative_test", "second-order");
  app->Options()->SetStringValue("derivative_test_print_all", "yes");
  app->Options()->SetNumericValue("point_perturbation_radius", 0.0);
  app->Options()->SetNumericValue("derivative_test_tol", 1e-5);
  app->Options()->SetIntegerValue("max_iter", 0);
  if (app->Initialize() != Ipopt::Solve_Succeeded) throw Error("PoseOptimizer: Ipopt initialisation failed");
  app->Jnlst()->AddJournal(new StringJournal(&report, Ipopt::J_ITERSUMMARY));
  Ipopt::SmartPtr<PoseTnlp> t = new PoseTnlp(*nlp_, state_);
  t->configure(0, in.num_knots, false, nullptr, nullptr);
  t->setStartPoint(x);
  app->OptimizeTNLP(Ipopt::GetRawPtr(t));
  return report;
}

}  // namespace locoman
