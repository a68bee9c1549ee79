#include "locoman/runtime/run_report.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <sys/stat.h>

#include "locoman/core/error.hpp"
#include "locoman/core/json_writer.hpp"
#include "locoman/runtime/output_dir.hpp"

namespace locoman {

void makeDirectories(const std::string& dir) {
  std::string path;
  std::stringstream ss(dir);
  std::string part;
  if (!dir.empty() && dir[0] == '/') path = "/";
  while (std::getline(ss, part, '/')) {
    if (part.empty()) continue;
    path += part + "/";
    if (mkdir(path.c_str(), 0755) != 0 && errno != EEXIST) throw Error("cannot create output folder " + path);
  }
}

RunReport::RunReport(std::string scenario, std::uint64_t row_every_ticks, double tick_s)
    : scenario_(std::move(scenario)), row_every_ticks_(row_every_ticks ? row_every_ticks : 1), tick_s_(tick_s) {}

void RunReport::setMetricsWindow(std::uint64_t from_tick) {
  has_window_ = true;
  window_from_tick_ = from_tick;
  metrics_["metrics_from_s"] = static_cast<double>(from_tick) * tick_s_;
}

bool RunReport::ok() const { return ok_ && !(has_window_ && ticks_ <= window_from_tick_); }

void RunReport::reserve(std::uint64_t ticks) { rows_.reserve(ticks / row_every_ticks_ + 2); }

void RunReport::onCycle(const CycleInput& in, const SimTruth& truth, const CycleOutput& out) {
  if (in.tick % row_every_ticks_ != 0) return;
  const MissionDiagnostics& m = out.diag.mission;
  const int held = m.held_object >= 0 && m.held_object < kMaxObservedObjects ? m.held_object : 0;
  // The world as it is (the truth record), the controller's estimate beside it (diag.estimation).
  const ObjectObservation& ob = truth.objects[static_cast<std::size_t>(held)];
  rows_.push_back(Row{static_cast<double>(in.tick) * tick_s_, truth.base.position_m, truth.base.rpy_rad, in.q_rad, out.phase,
                      m.ref_height_m, m.ref_roll_rad, m.ref_pitch_rad, out.diag.arm.q_rad, m.arm_q_target_rad,
                      out.diag.arm.tau_nm, m.arm_tau_ff_nm, static_cast<int>(out.gripper),
                      ob.valid ? ob.position_m : Vec3(Vec3::Constant(NAN)), m.manipulation_force_world_n,
                      truth.door.valid ? truth.door.angle_rad : NAN});
}

std::string RunReport::summaryJson() const {
  std::ostringstream s;
  std::map<std::string, std::string> notes = notes_;
  const bool window_empty = has_window_ && ticks_ <= window_from_tick_;
  if (window_empty)
    notes["ok"] = "run too short: it ended before the metrics window starting at " +
                  jsonNumber(static_cast<double>(window_from_tick_) * tick_s_) + " s";
  std::string status = status_.empty() ? (ok() ? "succeeded" : "failed") : status_;
  std::string reason = reason_;
  if (window_empty && (status_.empty() || status_ == "succeeded")) {
    status = "failed";
    reason = notes["ok"];
  }
  s << "{\n  \"scenario\": " << jsonString(scenario_) << ",\n  \"ok\": " << (ok() ? "true" : "false")
    << ",\n  \"status\": " << jsonString(status) << ",\n  \"reason\": " << (reason.empty() ? "null" : jsonString(reason))
    << ",\n  \"ticks\": " << ticks_ << ",\n  \"sim_time_s\": " << jsonNumber(static_cast<double>(ticks_) * tick_s_)
    << ",\n  \"state_hash\": " << jsonString(state_hash_) << ",\n  \"metrics\": {";
  bool first = true;
  for (const auto& [k, v] : metrics_) {
    s << (first ? "\n" : ",\n") << "    " << jsonString(k) << ": " << jsonNumber(v);
    first = false;
  }
  s << (first ? "}" : "\n  }");
  if (!notes.empty()) {
    s << ",\n  \"notes\": {";
    first = true;
    for (const auto& [k, v] : notes) {
      s << (first ? "\n" : ",\n") << "    " << jsonString(k) << ": " << jsonString(v);
      first = false;
    }
    s << "\n  }";
  }
  for (const auto& [k, v] : json_) s << ",\n  " << jsonString(k) << ": " << v;
  s << "\n}\n";
  return s.str();
}

std::string RunReport::timeseriesCsv() const {
  std::ostringstream f;
  f << "t_s,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad";
  static const char* kLeg[] = {"fr", "fl", "rr", "rl"};
  static const char* kJoint[] = {"hip", "thigh", "calf"};
  for (int l = 0; l < kNumLegs; ++l)
    for (int j = 0; j < kJointsPerLeg; ++j) f << ",q_" << kLeg[l] << "_" << kJoint[j] << "_rad";
  f << ",phase,ref_height_m,ref_roll_rad,ref_pitch_rad,arm_q_rad,arm_q_target_rad,arm_tau_nm,arm_tau_ff_nm,gripper,"
       "object_x_m,object_y_m,object_z_m,fm_x_n,fm_y_n,fm_z_n,door_angle_rad\n";
  char buf[64];
  for (const Row& r : rows_) {
    std::snprintf(buf, sizeof buf, "%.3f", r.t_s);
    f << buf;
    for (double v : {r.p.x(), r.p.y(), r.p.z(), r.rpy.x(), r.rpy.y(), r.rpy.z()}) {
      std::snprintf(buf, sizeof buf, ",%.6f", v);
      f << buf;
    }
    for (double v : r.q) {
      std::snprintf(buf, sizeof buf, ",%.6f", v);
      f << buf;
    }
    f << "," << r.phase;
    for (double v : {r.ref_z, r.ref_roll, r.ref_pitch, r.arm_q, r.arm_q_target, r.arm_tau, r.arm_tau_ff}) {
      std::snprintf(buf, sizeof buf, ",%.6f", v);
      f << buf;
    }
    f << "," << r.gripper;
    for (double v : {r.object.x(), r.object.y(), r.object.z(), r.fm.x(), r.fm.y(), r.fm.z(), r.door}) {
      std::snprintf(buf, sizeof buf, ",%.6f", v);
      f << buf;
    }
    f << "\n";
  }
  return f.str();
}

void RunReport::write(OutputDir& out) const {
  out.write("timeseries.csv", timeseriesCsv());
  out.write("summary.json", summaryJson());
  out.commit();
}

void RunReport::write(const std::string& dir) const {
  makeDirectories(dir);
  writeFileAtomically(dir + "/timeseries.csv", timeseriesCsv());
  writeFileAtomically(dir + "/summary.json", summaryJson());
}

}  // namespace locoman
