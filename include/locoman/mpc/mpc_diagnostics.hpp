#pragma once
/// @file
/// The MPC's diagnostics block carried in every CycleOutput (owned by the mpc layer).

#include <cstdint>

#include "locoman/core/field_visitor.hpp"

namespace locoman {

enum class QpStatus : int;  // qp/qp_solver.hpp
EnumNames enumNames(QpStatus);

struct MpcDiagnostics {
  std::uint32_t solves = 0;          ///< MPC solves attempted
  std::uint32_t failures = 0;        ///< failed or iteration-capped solves (previous plan reused)
  std::int32_t last_status = 0;      ///< solver status of the latest solve (0 = ok)
  std::int32_t last_iterations = 0;
  std::uint32_t consecutive_failures = 0;  ///< failures since the last optimal solve
  double last_cost = 0.0;            ///< eq:cost of the latest optimal solve
};

/// Every field once, for the log codec (append new fields at the end).
inline void visit(FieldVisitor& v, MpcDiagnostics& d) {
  v.field({"solves"}, d.solves);
  v.field({"failures"}, d.failures);
  visitEnumAs<QpStatus>(v, {"last_status"}, d.last_status);
  v.field({"last_iterations"}, d.last_iterations);
  v.field({"consecutive_failures"}, d.consecutive_failures);
  v.field({"last_cost"}, d.last_cost);
}

}  // namespace locoman
