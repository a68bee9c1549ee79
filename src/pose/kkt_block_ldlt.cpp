#include "locoman/pose/kkt_block_ldlt.hpp"

#include <HSLLoader.h>

#include <Eigen/Dense>

#include <algorithm>
#include <climits>
#include <cmath>
#include <utility>

#include "locoman/core/error.hpp"

namespace locoman::kkt {
namespace {

// Bunch-Kaufman's pivot threshold: minimises the bound on element growth.
const double kAlpha = (1.0 + std::sqrt(17.0)) / 8.0;
// A pivot column whose largest entry has cancelled to this fraction of its
// size before elimination is numerically zero (64 ulps).
constexpr double kZeroPivotRelative = 64.0 * 2.220446049250313e-16;

// IW layout written by factor() and read by solve().
constexpr int kIwN = 0, kIwLeaves = 1, kIwBlocks = 2, kIwNz = 3, kIwIndep = 4, kIwIndepLen = 5, kIwHeader = 6;

/// The matrix graph: per node its summed diagonal and its distinct
/// neighbours with summed values. The pattern part (neighbours, where each
/// triplet lands, the connected components) is a function of IRN / ICN only
/// and is rebuilt only when they change (compared entry by entry: Ipopt
/// passes the same pattern to every factorisation of a solve).
struct Graph {
  // pattern
  int n = -1, nz = -1;
  std::vector<int> irn, icn;      // the pattern this was built from
  std::vector<int> start;         // CSR over off-diagonal neighbours, n + 1
  std::vector<int> nbr;
  std::vector<int> slot_i, slot_j;  // per triplet: its entry in row i and in row j; -1 diagonal, -2 out of range
  std::vector<int> comp_first, comp_nodes;  // components: nodes ascending, components by smallest node
  int out_of_range = 0;
  // values
  std::vector<double> diag;
  std::vector<double> val;
  // scratch
  std::vector<int> fill, marker, raw_i, raw_j, merged, parent, comp_of_root;
};

int findRoot(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

void buildPattern(int n, int nz, const int* irn, const int* icn, Graph& g) {
  g.n = n;
  g.nz = nz;
  g.irn.assign(irn, irn + nz);
  g.icn.assign(icn, icn + nz);
  g.start.assign(n + 1, 0);
  g.out_of_range = 0;
  for (int t = 0; t < nz; ++t) {
    const int i = irn[t] - 1, j = icn[t] - 1;
    if (i < 0 || i >= n || j < 0 || j >= n) {
      ++g.out_of_range;
      continue;
    }
    if (i == j) continue;
    ++g.start[i + 1];
    ++g.start[j + 1];
  }
  for (int i = 0; i < n; ++i) g.start[i + 1] += g.start[i];
  std::vector<int>& fill = g.fill;
  fill.assign(g.start.begin(), g.start.end() - 1);
  g.nbr.assign(g.start[n], 0);
  g.raw_i.assign(nz, -2);
  g.raw_j.assign(nz, -2);
  for (int t = 0; t < nz; ++t) {
    const int i = irn[t] - 1, j = icn[t] - 1;
    if (i < 0 || i >= n || j < 0 || j >= n) continue;
    if (i == j) {
      g.raw_i[t] = g.raw_j[t] = -1;
      continue;
    }
    g.raw_i[t] = fill[i];
    g.nbr[fill[i]++] = j;
    g.raw_j[t] = fill[j];
    g.nbr[fill[j]++] = i;
  }
  // Merge duplicate neighbours per row, compacting in place; the order within
  // a row is first appearance (fixed by the triplet order).
  g.marker.assign(n, -1);
  g.merged.assign(g.start[n], -1);
  int out = 0;
  for (int i = 0; i < n; ++i) {
    const int begin = g.start[i], end = g.start[i + 1];
    g.start[i] = out;
    for (int p = begin; p < end; ++p) {
      const int j = g.nbr[p];
      if (g.marker[j] >= g.start[i]) {
        g.merged[p] = g.marker[j];
        continue;
      }
      g.marker[j] = out;
      g.merged[p] = out;
      g.nbr[out++] = j;
    }
  }
  g.start[n] = out;
  g.nbr.resize(out);
  g.slot_i.resize(nz);
  g.slot_j.resize(nz);
  for (int t = 0; t < nz; ++t) {
    g.slot_i[t] = g.raw_i[t] >= 0 ? g.merged[g.raw_i[t]] : g.raw_i[t];
    g.slot_j[t] = g.raw_j[t] >= 0 ? g.merged[g.raw_j[t]] : g.raw_j[t];
  }
  // Connected components (union-find; the smaller root wins, so a component's root is its smallest node).
  std::vector<int>& parent = g.parent;
  parent.resize(n);
  for (int i = 0; i < n; ++i) parent[i] = i;
  for (int i = 0; i < n; ++i)
    for (int p = g.start[i]; p < g.start[i + 1]; ++p) {
      const int ri = findRoot(parent, i), rj = findRoot(parent, g.nbr[p]);
      if (ri != rj) parent[std::max(ri, rj)] = std::min(ri, rj);
    }
  std::vector<int>& comp_of_root = g.comp_of_root;
  comp_of_root.assign(n, -1);
  std::vector<int> count;
  for (int i = 0; i < n; ++i) {
    const int r = findRoot(parent, i);
    if (comp_of_root[r] < 0) {
      comp_of_root[r] = static_cast<int>(count.size());
      count.push_back(0);
    }
    ++count[comp_of_root[r]];
  }
  g.comp_first.assign(count.size() + 1, 0);
  for (std::size_t c = 0; c < count.size(); ++c) g.comp_first[c + 1] = g.comp_first[c] + count[c];
  fill.assign(g.comp_first.begin(), g.comp_first.end() - 1);
  g.comp_nodes.assign(n, 0);
  for (int i = 0; i < n; ++i) g.comp_nodes[fill[comp_of_root[findRoot(parent, i)]]++] = i;
}

void buildGraph(int n, int nz, const int* irn, const int* icn, const double* a, Graph& g) {
  const bool same = g.n == n && g.nz == nz && std::equal(irn, irn + nz, g.irn.begin()) &&
                    std::equal(icn, icn + nz, g.icn.begin());
  if (!same) buildPattern(n, nz, irn, icn, g);
  g.diag.assign(n, 0.0);
  g.val.assign(g.nbr.size(), 0.0);
  if (a == nullptr) return;
  for (int t = 0; t < nz; ++t) {
    const int si = g.slot_i[t];
    if (si == -1) g.diag[irn[t] - 1] += a[t];
    else if (si >= 0) {
      g.val[si] += a[t];
      g.val[g.slot_j[t]] += a[t];
    }
  }
}

/// Dense blocks of the nodes still alive: block of each node, nodes per block in ascending order.
struct Blocks {
  int count = 0;
  std::vector<int> first;   // per block: start in `order`
  std::vector<int> size;
  std::vector<int> order;   // alive nodes, block by block, ascending within a block
};

/// The components of the alive nodes. Leaf elimination removes nodes of
/// degree one, which never disconnects the rest: they are the pattern's
/// components less the eliminated nodes.
void findBlocks(const Graph& g, const std::vector<char>& alive, Blocks& b) {
  b.count = 0;
  b.first.clear();
  b.size.clear();
  b.order.clear();
  const int comps = static_cast<int>(g.comp_first.size()) - 1;
  for (int c = 0; c < comps; ++c) {
    const int f = static_cast<int>(b.order.size());
    for (int q = g.comp_first[c]; q < g.comp_first[c + 1]; ++q)
      if (alive[g.comp_nodes[q]]) b.order.push_back(g.comp_nodes[q]);
    if (static_cast<int>(b.order.size()) == f) continue;
    b.first.push_back(f);
    b.size.push_back(static_cast<int>(b.order.size()) - f);
    ++b.count;
  }
}

/// Everything factor() builds on the way, reused between calls.
struct Workspace {
  Graph graph;
  Blocks blocks;
  std::vector<char> alive, blocked, in_set;
  std::vector<int> degree, queue, leaf_node, leaf_nbr, block_of, candidates, by_degree, set_node, set_start, set_nbr,
      dense_pos, dense_first, dense_size, dense_order;
  std::vector<double> set_d, set_val;
  std::vector<double> leaf_d, leaf_l, colmax0;
  std::vector<std::int64_t> offset;
};

/// Scratch kept between calls (capacity only: every call rewrites what it
/// reads). One per thread, shared by the analysis and the factorisation, so
/// that the pattern the analysis built is the one the first factorisation of
/// the same IRN / ICN finds: building it once, not twice, takes about a third
/// of the slice that factors a new structure (a cold solve's first tick).
Workspace& threadWorkspace() {
  thread_local Workspace ws;
  return ws;
}

/// Bunch-Kaufman LDL^T of the m x m column-major matrix M (lower triangle
/// used), in place: L below the diagonal, D on the diagonal (and M(k+1, k) of
/// a 2x2 pivot). ipiv[k] >= 0: 1x1 pivot, rows k and ipiv[k] swapped;
/// ipiv[k] = ipiv[k+1] = -(p + 1): 2x2 pivot at k, k+1, rows k+1 and p swapped.
/// `colmax0[k]`: column k's largest entry before elimination (zero-pivot test).
void denseBunchKaufman(int m, double* M, int* ipiv, const double* colmax0, int& negative, int& zero) {
  Eigen::Map<Eigen::MatrixXd> A(M, m, m);
  Eigen::Matrix<double, Eigen::Dynamic, 2> w(m, 2);  // the 2x2 pivot's new L columns
  int k = 0;
  while (k < m) {
    int kstep = 1;
    const int rem = m - k - 1;  // rows below k
    const double absakk = std::fabs(A(k, k));
    int imax = k;
    double colmax = 0.0;
    if (rem > 0) {
      Eigen::Index i = 0;
      colmax = A.col(k).segment(k + 1, rem).cwiseAbs().maxCoeff(&i);
      imax = k + 1 + static_cast<int>(i);
    }
    if (std::max(absakk, colmax) <= kZeroPivotRelative * colmax0[k]) {
      // The column cancelled to roundoff: a zero eigenvalue; nothing to eliminate.
      ++zero;
      A.col(k).tail(m - k).setZero();
      ipiv[k] = k;
      k += 1;
      continue;
    }
    int kp = k;
    if (absakk < kAlpha * colmax) {
      // Largest off-diagonal entry of row / column imax in the trailing matrix.
      double rowmax = A.row(imax).segment(k, imax - k).cwiseAbs().maxCoeff();
      if (imax + 1 < m) rowmax = std::max(rowmax, A.col(imax).tail(m - imax - 1).cwiseAbs().maxCoeff());
      if (absakk * rowmax >= kAlpha * colmax * colmax) kp = k;
      else if (std::fabs(A(imax, imax)) >= kAlpha * rowmax) kp = imax;
      else {
        kp = imax;
        kstep = 2;
      }
    }
    const int kk = k + kstep - 1;
    if (kp != kk) {
      // Symmetric interchange of rows and columns kk and kp in the trailing matrix (lower triangle).
      if (kp + 1 < m) A.col(kk).tail(m - kp - 1).swap(A.col(kp).tail(m - kp - 1));
      for (int j = kk + 1; j < kp; ++j) std::swap(A(j, kk), A(kp, j));
      std::swap(A(kk, kk), A(kp, kp));
      if (kstep == 2) std::swap(A(k + 1, k), A(kp, k));
    }
    if (kstep == 1) {
      const double d = A(k, k);
      if (d < 0.0) ++negative;
      if (rem > 0) {
        auto x = A.col(k).segment(k + 1, rem);
        A.block(k + 1, k + 1, rem, rem).selfadjointView<Eigen::Lower>().rankUpdate(x, -1.0 / d);
        x *= 1.0 / d;
      }
      ipiv[k] = kp;
    } else {
      const double a = A(k, k), b = A(k + 1, k), c = A(k + 1, k + 1);
      const double det = a * c - b * b;  // < 0 by the pivot choice: one negative, one positive eigenvalue
      negative += det < 0.0 ? 1 : (a + c < 0.0 ? 2 : 0);
      const int r2 = m - k - 2;
      if (r2 > 0) {
        // [w_k w_k+1] = [a_k a_k+1] D^-1, in LAPACK's scaled form (divides by the off-diagonal b).
        const double d11 = c / b, d22 = a / b;
        const double d21 = (1.0 / (d11 * d22 - 1.0)) / b;
        auto c0 = A.col(k).segment(k + 2, r2);
        auto c1 = A.col(k + 1).segment(k + 2, r2);
        w.col(0).head(r2) = d21 * (d11 * c0 - c1);
        w.col(1).head(r2) = d21 * (d22 * c1 - c0);
        A.block(k + 2, k + 2, r2, r2).triangularView<Eigen::Lower>() -=
            A.block(k + 2, k, r2, 2) * w.topRows(r2).transpose();
        c0 = w.col(0).head(r2);
        c1 = w.col(1).head(r2);
      }
      ipiv[k] = ipiv[k + 1] = -(kp + 1);
    }
    k += kstep;
  }
}

void denseSolve(int m, const double* M, const int* ipiv, double* bp) {
  const Eigen::Map<const Eigen::MatrixXd> A(M, m, m);
  Eigen::Map<Eigen::VectorXd> b(bp, m);
  int k = 0;
  while (k < m) {
    if (ipiv[k] >= 0) {
      if (ipiv[k] != k) std::swap(b[k], b[ipiv[k]]);
      const int rem = m - k - 1;
      if (rem > 0) b.segment(k + 1, rem) -= A.col(k).segment(k + 1, rem) * b[k];
      const double d = A(k, k);
      b[k] = d != 0.0 ? b[k] / d : 0.0;  // a zero pivot (singular): the minimum-effort pseudo-solution
      k += 1;
    } else {
      const int p = -ipiv[k] - 1;
      if (p != k + 1) std::swap(b[k + 1], b[p]);
      const int r2 = m - k - 2;
      if (r2 > 0) b.segment(k + 2, r2) -= A.col(k).segment(k + 2, r2) * b[k] + A.col(k + 1).segment(k + 2, r2) * b[k + 1];
      const double akm1k = A(k + 1, k);
      const double akm1 = A(k, k) / akm1k, ak = A(k + 1, k + 1) / akm1k;
      const double denom = akm1 * ak - 1.0;
      const double bkm1 = b[k] / akm1k, bk = b[k + 1] / akm1k;
      b[k] = (ak * bkm1 - bk) / denom;
      b[k + 1] = (akm1 * bk - bkm1) / denom;
      k += 2;
    }
  }
  k = m - 1;
  while (k >= 0) {
    const int rem = m - k - 1;
    if (ipiv[k] >= 0) {
      if (rem > 0) b[k] -= A.col(k).segment(k + 1, rem).dot(b.segment(k + 1, rem));
      if (ipiv[k] != k) std::swap(b[k], b[ipiv[k]]);
      k -= 1;
    } else {
      if (rem > 0) {
        b[k] -= A.col(k).segment(k + 1, rem).dot(b.segment(k + 1, rem));
        b[k - 1] -= A.col(k - 1).segment(k + 1, rem).dot(b.segment(k + 1, rem));
      }
      const int p = -ipiv[k] - 1;
      if (p != k) std::swap(b[k], b[p]);
      k -= 2;
    }
  }
}

}  // namespace

void analyseSizes(int n, int nz, const int* irn, const int* icn, std::int64_t& reals, std::int64_t& integers,
                  int& blocks) {
  Workspace& ws = threadWorkspace();
  Graph& g = ws.graph;
  buildGraph(n, nz, irn, icn, nullptr, g);
  // Without values no leaf is known to pass the pivot test: the bound has every node in the dense stage.
  std::vector<char>& alive = ws.alive;
  alive.assign(n, 1);
  Blocks& b = ws.blocks;
  findBlocks(g, alive, b);
  std::int64_t dense = 0;
  for (int c = 0; c < b.count; ++c) dense += static_cast<std::int64_t>(b.size[c]) * b.size[c];
  // Leaves (2 per node), the independent set (its pivots and couplings: at most n + the entries), the blocks.
  reals = nz + 2 * static_cast<std::int64_t>(n) + (static_cast<std::int64_t>(n) + nz) + dense;
  integers = kIwHeader + 2 * static_cast<std::int64_t>(n) + (2 * static_cast<std::int64_t>(n) + nz) +
             3 * static_cast<std::int64_t>(b.count) + 2 * static_cast<std::int64_t>(n);
  blocks = b.count;
}

FactorInfo factor(int n, int nz, const int* irn, const int* icn, double* a, std::int64_t la, int* iw,
                  std::int64_t liw, double pivot_tolerance) {
  FactorInfo info;
  if (n < 1) {
    info.status = -1;
    return info;
  }
  if (nz < 0) {
    info.status = -2;
    return info;
  }
  const double u = std::clamp(pivot_tolerance, 0.0, 0.5);

  Workspace& ws = threadWorkspace();
  Graph& g = ws.graph;
  buildGraph(n, nz, irn, icn, a, g);

  // Stage 2: leaf elimination, cascading, in a deterministic order.
  std::vector<char>& alive = ws.alive;
  alive.assign(n, 1);
  std::vector<int>& degree = ws.degree;
  degree.resize(n);
  for (int i = 0; i < n; ++i) degree[i] = g.start[i + 1] - g.start[i];
  std::vector<int>& queue = ws.queue;
  queue.clear();
  for (int i = 0; i < n; ++i)
    if (degree[i] == 1) queue.push_back(i);
  std::vector<int>& leaf_node = ws.leaf_node;
  std::vector<int>& leaf_nbr = ws.leaf_nbr;
  std::vector<double>& leaf_d = ws.leaf_d;
  std::vector<double>& leaf_l = ws.leaf_l;
  leaf_node.clear();
  leaf_nbr.clear();
  leaf_d.clear();
  leaf_l.clear();
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const int i = queue[q];
    if (!alive[i] || degree[i] != 1) continue;
    int j = -1;
    double aij = 0.0;
    for (int p = g.start[i]; p < g.start[i + 1]; ++p)
      if (alive[g.nbr[p]]) {
        j = g.nbr[p];
        aij = g.val[p];
        break;
      }
    const double d = g.diag[i];
    if (j < 0 || d == 0.0 || std::fabs(d) < u * std::fabs(aij)) continue;  // fails the pivot test: dense stage
    const double l = aij / d;
    g.diag[j] -= aij * l;
    alive[i] = 0;
    leaf_node.push_back(i);
    leaf_nbr.push_back(j);
    leaf_d.push_back(d);
    leaf_l.push_back(l);
    if (d < 0.0) ++info.negative_eigenvalues;
    if (--degree[j] == 1) queue.push_back(j);
  }
  const int L = static_cast<int>(leaf_node.size());

  // Stage 1 on what is left: independent blocks (components, with the set below still in them).
  Blocks& b = ws.blocks;
  findBlocks(g, alive, b);

  // Stage 3: an independent set of 1x1 pivots (no two adjacent, so no fill
  // between them), chosen by increasing degree: the inequality rows whose
  // slacks went as leaves come before the trunk variables they couple. A node
  // joins if its pivot passes |a_ii| >= u max_j |a_ij|; its elimination
  // updates the dense block of its neighbours by a rank-1 term.
  // Alive nodes by increasing degree, ascending within a degree (a counting sort).
  std::vector<int>& cand = ws.candidates;
  std::vector<int>& by_degree = ws.by_degree;
  int max_degree = 0;
  for (int i = 0; i < n; ++i)
    if (alive[i]) max_degree = std::max(max_degree, degree[i]);
  by_degree.assign(max_degree + 2, 0);
  for (int i = 0; i < n; ++i)
    if (alive[i]) ++by_degree[degree[i] + 1];
  for (int d = 0; d <= max_degree; ++d) by_degree[d + 1] += by_degree[d];
  cand.resize(by_degree[max_degree + 1]);
  for (int i = 0; i < n; ++i)
    if (alive[i]) cand[by_degree[degree[i]]++] = i;
  std::vector<char>& blocked = ws.blocked;
  std::vector<char>& in_set = ws.in_set;
  blocked.assign(n, 0);
  in_set.assign(n, 0);
  std::vector<int>& set_node = ws.set_node;
  std::vector<int>& set_start = ws.set_start;
  std::vector<int>& set_nbr = ws.set_nbr;
  std::vector<double>& set_d = ws.set_d;
  std::vector<double>& set_val = ws.set_val;  // a_ij of the set's couplings (l_ij = a_ij / d_i)
  set_node.clear();
  set_start.assign(1, 0);
  set_nbr.clear();
  set_d.clear();
  set_val.clear();
  for (const int i : cand) {
    if (blocked[i]) continue;
    const double d = g.diag[i];
    if (d == 0.0) continue;
    double amax = 0.0;
    for (int p = g.start[i]; p < g.start[i + 1]; ++p)
      if (alive[g.nbr[p]]) amax = std::max(amax, std::fabs(g.val[p]));
    if (std::fabs(d) < u * amax) continue;
    blocked[i] = 1;
    in_set[i] = 1;
    set_node.push_back(i);
    set_d.push_back(d);
    if (d < 0.0) ++info.negative_eigenvalues;
    for (int p = g.start[i]; p < g.start[i + 1]; ++p) {
      const int j = g.nbr[p];
      if (!alive[j]) continue;
      blocked[j] = 1;
      set_nbr.push_back(j);
      set_val.push_back(g.val[p]);
    }
    set_start.push_back(static_cast<int>(set_nbr.size()));
  }
  const int S = static_cast<int>(set_node.size());
  const int E = static_cast<int>(set_nbr.size());

  // The dense stage: per block the nodes neither leaves nor in the set.
  std::vector<int>& dense_pos = ws.dense_pos;
  dense_pos.assign(n, -1);
  std::vector<int>& dense_first = ws.dense_first;  // per block, compacted
  std::vector<int>& dense_size = ws.dense_size;
  std::vector<int>& dense_order = ws.dense_order;
  dense_first.clear();
  dense_size.clear();
  dense_order.clear();
  for (int c = 0; c < b.count; ++c) {
    const int f = static_cast<int>(dense_order.size());
    for (int q = 0; q < b.size[c]; ++q) {
      const int i = b.order[b.first[c] + q];
      if (in_set[i]) continue;
      dense_pos[i] = static_cast<int>(dense_order.size()) - f;
      dense_order.push_back(i);
    }
    if (static_cast<int>(dense_order.size()) == f) continue;  // nothing dense left in this block
    dense_first.push_back(f);
    dense_size.push_back(static_cast<int>(dense_order.size()) - f);
  }
  const int C = static_cast<int>(dense_first.size());
  std::int64_t dense = 0;
  std::vector<std::int64_t>& offset = ws.offset;
  offset.resize(C);
  for (int c = 0; c < C; ++c) {
    offset[c] = dense;
    dense += static_cast<std::int64_t>(dense_size[c]) * dense_size[c];
    info.max_block = std::max(info.max_block, dense_size[c]);
  }
  const int n_dense = static_cast<int>(dense_order.size());
  info.required_reals = nz + 2 * static_cast<std::int64_t>(L) + S + E + dense;
  info.required_integers = kIwHeader + 2 * static_cast<std::int64_t>(L) + 2 * static_cast<std::int64_t>(S) + E +
                           3 * static_cast<std::int64_t>(C) + 2 * static_cast<std::int64_t>(n_dense);
  info.blocks = C;
  info.leaf_pivots = L;
  info.set_pivots = S;
  if (info.required_integers > liw) {
    info.status = -3;
    return info;
  }
  if (info.required_reals > la || dense > INT_MAX) {
    info.status = -4;
    return info;
  }

  double* F = a + nz;  // factors after the values
  iw[kIwN] = n;
  iw[kIwLeaves] = L;
  iw[kIwBlocks] = C;
  iw[kIwNz] = nz;
  iw[kIwIndep] = S;
  iw[kIwIndepLen] = E;
  int* leaves = iw + kIwHeader;
  int* set = leaves + 2 * L;  // per set node: node, count, neighbours
  int* blocks = set + 2 * S + E;
  int* perm = blocks + 3 * C;
  int* ipiv = perm + n_dense;
  for (int t = 0; t < L; ++t) {
    leaves[2 * t] = leaf_node[t];
    leaves[2 * t + 1] = leaf_nbr[t];
    F[2 * t] = leaf_d[t];
    F[2 * t + 1] = leaf_l[t];
  }
  double* Fs = F + 2 * L;  // per set node: d, then l_j per neighbour
  {
    int* w = set;
    double* v = Fs;
    for (int t = 0; t < S; ++t) {
      const int cnt = set_start[t + 1] - set_start[t];
      *w++ = set_node[t];
      *w++ = cnt;
      *v++ = set_d[t];
      for (int q = set_start[t]; q < set_start[t + 1]; ++q) {
        *w++ = set_nbr[q];
        *v++ = set_val[q] / set_d[t];
      }
    }
  }
  double* D = Fs + S + E;
  std::fill(D, D + dense, 0.0);
  std::vector<int>& block_of = ws.block_of;
  block_of.assign(n, -1);
  for (int c = 0; c < C; ++c) {
    blocks[3 * c] = dense_first[c];
    blocks[3 * c + 1] = dense_size[c];
    blocks[3 * c + 2] = static_cast<int>(offset[c]);
    for (int q = 0; q < dense_size[c]; ++q) {
      perm[dense_first[c] + q] = dense_order[dense_first[c] + q];
      block_of[dense_order[dense_first[c] + q]] = c;
    }
  }
  // Assemble the dense blocks' lower triangles from the graph (diagonals carry the leaf updates).
  for (int i = 0; i < n; ++i) {
    const int c = block_of[i];
    if (c < 0) continue;
    const int m = dense_size[c];
    double* M = D + offset[c];
    const int pi = dense_pos[i];
    M[static_cast<std::size_t>(pi) * m + pi] = g.diag[i];
    for (int p = g.start[i]; p < g.start[i + 1]; ++p) {
      const int j = g.nbr[p];
      if (j < i || block_of[j] != c) continue;  // each pair once; leaves and the set are apart
      const int pj = dense_pos[j];
      M[static_cast<std::size_t>(std::min(pi, pj)) * m + std::max(pi, pj)] = g.val[p];
    }
  }
  // The set's eliminations: A_jk -= a_ij a_ik / d_i over each set node's neighbours (all in one block).
  for (int t = 0; t < S; ++t) {
    const int q0 = set_start[t], q1 = set_start[t + 1];
    if (q0 == q1) continue;
    const int c = block_of[set_nbr[q0]];
    const int m = dense_size[c];
    double* M = D + offset[c];
    const double inv = 1.0 / set_d[t];
    for (int x = q0; x < q1; ++x) {
      const int px = dense_pos[set_nbr[x]];
      const double lx = set_val[x] * inv;
      for (int y = q0; y < q1; ++y) {
        const int py = dense_pos[set_nbr[y]];
        if (py > px) continue;  // lower triangle: row px >= column py
        M[static_cast<std::size_t>(py) * m + px] -= lx * set_val[y];
      }
    }
  }
  std::vector<double>& colmax0 = ws.colmax0;
  int zero = 0;
  for (int c = 0; c < C; ++c) {
    const int m = dense_size[c];
    double* M = D + offset[c];
    colmax0.assign(m, 0.0);
    for (int j = 0; j < m; ++j)
      for (int i = j; i < m; ++i) {
        const double v = std::fabs(M[static_cast<std::size_t>(j) * m + i]);
        colmax0[j] = std::max(colmax0[j], v);
        colmax0[i] = std::max(colmax0[i], v);
      }
    denseBunchKaufman(m, M, ipiv + dense_first[c], colmax0.data(), info.negative_eigenvalues, zero);
  }
  info.rank = n - zero;
  info.status = zero > 0 ? 3 : 0;
  return info;
}

void solve(int n, const double* a, const int* iw, double* rhs) {
  const int L = iw[kIwLeaves], C = iw[kIwBlocks], nz = iw[kIwNz], S = iw[kIwIndep], E = iw[kIwIndepLen];
  const double* F = a + nz;
  const int* leaves = iw + kIwHeader;
  const int* set = leaves + 2 * L;
  const int* blocks = set + 2 * S + E;
  const int* perm = blocks + 3 * C;
  const int* ipiv = perm + (n - L - S);  // one pivot entry per dense node
  const double* Fs = F + 2 * L;
  const double* D = Fs + S + E;
  // Forward, in elimination order: leaves (b_j -= l b_i), then the set (b_j -= l_j b_i per neighbour).
  for (int t = 0; t < L; ++t) rhs[leaves[2 * t + 1]] -= F[2 * t + 1] * rhs[leaves[2 * t]];
  {
    const int* w = set;
    const double* v = Fs;
    for (int t = 0; t < S; ++t) {
      const int i = *w++, cnt = *w++;
      ++v;  // d
      const double bi = rhs[i];
      for (int q = 0; q < cnt; ++q) rhs[*w++] -= *v++ * bi;
    }
  }
  thread_local std::vector<double> x;
  for (int c = 0; c < C; ++c) {
    const int first = blocks[3 * c], m = blocks[3 * c + 1], off = blocks[3 * c + 2];
    x.resize(m);
    for (int q = 0; q < m; ++q) x[q] = rhs[perm[first + q]];
    denseSolve(m, D + off, ipiv + first, x.data());
    for (int q = 0; q < m; ++q) rhs[perm[first + q]] = x[q];
  }
  // Backward: the set (x_i = b_i / d - sum_j l_j x_j), then the leaves in reverse (x_i = b_i / d - l x_j).
  {
    const int* w = set;
    const double* v = Fs;
    for (int t = 0; t < S; ++t) {
      const int i = *w++, cnt = *w++;
      double xi = rhs[i] / *v++;
      for (int q = 0; q < cnt; ++q) xi -= *v++ * rhs[*w++];
      rhs[i] = xi;
    }
  }
  for (int t = L - 1; t >= 0; --t) {
    const int i = leaves[2 * t], j = leaves[2 * t + 1];
    rhs[i] = rhs[i] / F[2 * t] - F[2 * t + 1] * rhs[j];
  }
}

// --- MA27's calling convention (HSLLoader.h) for Ipopt's Ma27TSolverInterface.

namespace {

void lmMa27Id(int* icntl, double* cntl) {
  for (int i = 0; i < 30; ++i) icntl[i] = 0;
  for (int i = 0; i < 5; ++i) cntl[i] = 0.0;
  cntl[0] = 0.1;  // relative pivot tolerance u (Ipopt overwrites it with ma27_pivtol)
}

void clearInfo(int* info) {
  for (int i = 0; i < 20; ++i) info[i] = 0;
}

int toInt(std::int64_t v) { return v > INT_MAX ? INT_MAX : static_cast<int>(v); }

void lmMa27Ad(int* N, int* NZ, const int* IRN, const int* ICN, int*, int*, int*, int*, int* NSTEPS,
                         int*, int*, double*, int* INFO, double* OPS) {
  clearInfo(INFO);
  *OPS = 0.0;
  if (*N < 1) {
    INFO[0] = -1;
    INFO[1] = *N;
    return;
  }
  if (*NZ < 0) {
    INFO[0] = -2;
    INFO[1] = *NZ;
    return;
  }
  for (int t = 0; t < *NZ; ++t)
    if (IRN[t] < 1 || IRN[t] > *N || ICN[t] < 1 || ICN[t] > *N) ++INFO[1];
  if (INFO[1] > 0) {
    INFO[0] = 1;  // entries out of range (MA27's warning; Ipopt stops on it)
    return;
  }
  std::int64_t reals = 0, integers = 0;
  int blocks = 0;
  analyseSizes(*N, *NZ, IRN, ICN, reals, integers, blocks);
  if (reals > INT_MAX) {
    INFO[0] = -4;
    INFO[1] = INT_MAX;
    return;
  }
  INFO[4] = toInt(reals);
  INFO[5] = toInt(integers);
  *NSTEPS = std::max(1, blocks);
}

void lmMa27Bd(int* N, int* NZ, const int* IRN, const int* ICN, double* A, int* LA, int* IW, int* LIW, int*,
                         int*, int* MAXFRT, int*, int*, double* CNTL, int* INFO) {
  clearInfo(INFO);
  const FactorInfo f = factor(*N, *NZ, IRN, ICN, A, *LA, IW, *LIW, CNTL[0]);
  INFO[0] = f.status;
  if (f.status == 3) INFO[1] = f.rank;
  else if (f.status == -3) INFO[1] = toInt(f.required_integers);
  else if (f.status == -4) INFO[1] = toInt(f.required_reals);
  INFO[14] = f.negative_eigenvalues;
  *MAXFRT = std::max(1, f.max_block);
}

void lmMa27Cd(int* N, double* A, int*, int* IW, int*, double*, int*, double* RHS, int*, int*, int*,
                         double*) {
  solve(*N, A, IW, RHS);
}

}  // namespace

void registerKktSolverWithIpopt() { LSL_setMA27(&lmMa27Ad, &lmMa27Bd, &lmMa27Cd, &lmMa27Id); }

// --- owner

KktSolver::KktSolver(int n, std::vector<int> rows, std::vector<int> cols) : n_(n) {
  if (rows.size() != cols.size()) throw Error("KktSolver: rows and cols differ in length");
  irn_.resize(rows.size());
  icn_.resize(cols.size());
  for (std::size_t t = 0; t < rows.size(); ++t) {
    irn_[t] = rows[t] + 1;
    icn_[t] = cols[t] + 1;
  }
  std::int64_t reals = 0, integers = 0;
  int blocks = 0;
  analyseSizes(n_, static_cast<int>(irn_.size()), irn_.data(), icn_.data(), reals, integers, blocks);
  a_.assign(static_cast<std::size_t>(reals), 0.0);
  iw_.assign(static_cast<std::size_t>(integers), 0);
}

FactorInfo KktSolver::factor(const std::vector<double>& values, double pivot_tolerance) {
  if (values.size() != irn_.size()) throw Error("KktSolver: one value per triplet expected");
  std::copy(values.begin(), values.end(), a_.begin());
  return kkt::factor(n_, static_cast<int>(irn_.size()), irn_.data(), icn_.data(), a_.data(),
                     static_cast<std::int64_t>(a_.size()), iw_.data(), static_cast<std::int64_t>(iw_.size()),
                     pivot_tolerance);
}

void KktSolver::solve(std::vector<double>& rhs) const {
  if (static_cast<int>(rhs.size()) != n_) throw Error("KktSolver: right-hand side of the wrong size");
  kkt::solve(n_, a_.data(), iw_.data(), rhs.data());
}

}  // namespace locoman::kkt
