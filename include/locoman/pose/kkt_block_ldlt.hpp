#pragma once
/// @file
/// A sparse symmetric indefinite LDL^T solver for the KKT systems Ipopt builds
/// from the pose NLP, and its registration as Ipopt's linear solver.
///
/// Why: the stacked pose NLP is block-diagonal per knot, so its KKT matrix
/// splits into one small independent system per knot (10 variables, the
/// constraint rows and the inequality slacks of that knot: 24 to 67 rows).
/// MUMPS factors them correctly, but its fixed cost per call (option
/// parsing, memory bookkeeping for save/restore) is most of the pose
/// optimiser's time (docs/performance.md, "KKT solver"). This solver does
/// what the structure allows and nothing else:
///  1. independent blocks: the connected components of the matrix graph;
///  2. leaf elimination: a node with exactly one neighbour (an inequality's
///     slack: diagonal Sigma_s + delta_s, coupled to its constraint row only)
///     is eliminated with a 1x1 pivot when it passes the relative pivot test
///     |a_ii| >= u |a_ij| (u: Ipopt's pivot tolerance), with no fill beyond its
///     neighbour's diagonal; eliminations cascade to new leaves;
///  3. an independent set of 1x1 pivots (no two adjacent), chosen by
///     increasing degree, each passing the same pivot test: the inequality
///     rows once their slacks are gone (diagonal -delta_d - s/z), which
///     couple to a few trunk variables only; each elimination is a rank-1
///     update of its neighbours' dense block, with no fill elsewhere;
///  4. the rest of each block (the knot's variables and equality rows):
///     dense LDL^T with Bunch-Kaufman partial pivoting (1x1 and 2x2 pivots,
///     growth factor bounded, alpha = (1 + sqrt 17) / 8).
/// Inertia (negative eigenvalues, Sylvester) comes from the pivots; a pivot
/// column that cancels to roundoff of its original size counts as a zero
/// eigenvalue and the matrix is reported singular (Ipopt then regularises).
///
/// Ipopt interface: Ipopt 3.11 has no public hook for a custom linear solver
/// but one: its linear-solver loader accepts MA27-style entry points at run
/// time (LSL_setMA27, HSLLoader.h). registerKktSolverWithIpopt() installs the
/// four functions below there, and the pose optimiser then selects
/// `linear_solver ma27` with `linear_system_scaling none`. These functions are
/// locoman's code with MA27's calling convention (argument lists, INFO codes
/// Ipopt reads), not HSL's MA27; every piece of state lives in the caller's
/// arrays (IKEEP, IW, A), so they are reentrant and deterministic.
///
/// Storage (1-based Fortran indices in IRN / ICN, entries (i, j) and (j, i)
/// are the same entry, duplicates are summed, as MA27 specifies):
///  - analyse: computes the workspace sizes (INFO(5) reals, INFO(6) integers);
///  - factor: A[0, NZ) holds the values on entry (kept); the factors follow them;
///    IW receives everything solve needs;
///  - solve: reads A and IW only.

#include <cstdint>
#include <vector>

namespace locoman::kkt {

/// What one factorisation found.
struct FactorInfo {
  int status = 0;          ///< 0 ok, 3 singular (rank < n), -3 IW too small, -4 A too small, -1 bad n, -2 bad nz
  int rank = 0;            ///< n less the zero pivots
  int negative_eigenvalues = 0;
  int blocks = 0;          ///< independent blocks of the dense stage
  int leaf_pivots = 0;     ///< nodes eliminated as leaves
  int set_pivots = 0;      ///< nodes eliminated as the independent set
  int max_block = 0;       ///< largest dense block (MA27's MAXFRT)
  std::int64_t required_reals = 0;    ///< A entries needed (status -4)
  std::int64_t required_integers = 0; ///< IW entries needed (status -3)
};

/// Upper bounds of the workspace for the pattern (before values are known).
void analyseSizes(int n, int nz, const int* irn, const int* icn, std::int64_t& reals, std::int64_t& integers,
                  int& blocks);
/// Factors the matrix whose values are a[0, nz); `pivot_tolerance` is u above (clamped to [0, 0.5]).
FactorInfo factor(int n, int nz, const int* irn, const int* icn, double* a, std::int64_t la, int* iw,
                  std::int64_t liw, double pivot_tolerance);
/// Solves A x = rhs in place with the factors of factor().
void solve(int n, const double* a, const int* iw, double* rhs);

/// Installs the solver as Ipopt's MA27 (idempotent, process-wide).
void registerKktSolverWithIpopt();

/// A convenience owner of the arrays (tests, benchmarks).
class KktSolver {
 public:
  /// Triplets with 0-based indices.
  KktSolver(int n, std::vector<int> rows, std::vector<int> cols);
  /// Factors with `values` (same order as the triplets).
  FactorInfo factor(const std::vector<double>& values, double pivot_tolerance = 1e-8);
  /// Solves in place; factor() must have succeeded.
  void solve(std::vector<double>& rhs) const;

 private:
  int n_;
  std::vector<int> irn_, icn_;
  std::vector<double> a_;
  std::vector<int> iw_;
};

}  // namespace locoman::kkt
