#include "locoman/mission/mission.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <set>
#include <sstream>

#include "locoman/can/can_fault_config.hpp"
#include "locoman/core/input_file.hpp"

namespace locoman {
namespace {

constexpr double kBig = 1e6;          // generous bound for positions
constexpr double kMaxTime_s = 3600.0; // any duration in a mission file
constexpr double kMaxSpeed_mps = 2.0;

std::string num(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

const char* const kKindNames[kNumPhaseKinds] = {"stand", "approach", "grasp", "lift",  "carry",
                                                "place", "release",  "open_door", "walk", "wait"};

/// Collects problems: every check runs, its Error (if any) becomes one line.
/// Subtrees whose parse stopped early are remembered so their unread keys
/// are not reported as unknown on top of the real problem.
class Problems {
 public:
  /// Runs `f`; on Error records it and returns false.
  bool check(const std::function<void()>& f, const std::string& skip_unknown_below = "") {
    try {
      f();
      return true;
    } catch (const MissionError& e) {
      for (const auto& p : e.problems()) list_.push_back(p);
    } catch (const Error& e) {  // several lines: several problems (e.g. bad override paths)
      std::string line;
      for (const char* c = e.what(); *c; ++c) {
        if (*c == '\n') {
          list_.push_back(line);
          line.clear();
        } else {
          line += *c;
        }
      }
      if (!line.empty()) list_.push_back(line);
    }
    if (!skip_unknown_below.empty()) skipped_.push_back(skip_unknown_below);
    return false;
  }
  void add(const std::string& p) { list_.push_back(p); }
  void skipUnknownBelow(const std::string& path) { skipped_.push_back(path); }
  /// Adds the unknown keys of `root`, except below skipped subtrees.
  void addUnknown(const ConfigNode& root) {
    for (const auto& u : root.unknownKeys()) {
      bool skip = false;
      for (const auto& s : skipped_)
        skip = skip || u.first == s || u.first.compare(0, s.size() + 1, s + ".") == 0 ||
               u.first.compare(0, s.size() + 1, s + "[") == 0;
      if (!skip) list_.push_back(u.second);
    }
  }
  void throwIfAny() const {
    if (!list_.empty()) throw MissionError(list_);
  }

 private:
  std::vector<std::string> list_;
  std::vector<std::string> skipped_;
};

/// Reads phase parameters into `p`. In the defaults file (`required`) every
/// tunable key must be present; in a mission a tunable key is optional and
/// falls back to the value already in the field.
struct Reader {
  const ConfigNode& n;
  Problems& pr;
  bool required;
  double tick_s = 0.0;  ///< durations must be 0 or at least this (0: no tick check)

  void number(const std::string& key, double min, double max, double& field) const {
    if (!required && !n.has(key)) return;
    pr.check([&] { field = n.getDouble(key, min, max); });
  }
  /// A time or length that must be strictly positive.
  void positive(const std::string& key, double max, double& field) const {
    if (!required && !n.has(key)) return;
    pr.check([&] {
      const double v = n.getDouble(key, -kBig, kBig);
      if (!(v > 0.0)) n.fail(key, "must be > 0, got " + num(v));
      if (v > max) n.fail(key, "must be <= " + num(max) + ", got " + num(v));
      field = v;
    });
  }
  /// A duration in seconds, at most `max`; > 0 unless `may_be_zero`. A
  /// non-zero duration shorter than one tick is rejected: the phase counts
  /// whole ticks, so it would silently become one tick (or none).
  void duration(const std::string& key, double max, bool may_be_zero, double& field) const {
    if (!required && !n.has(key)) return;
    pr.check([&] {
      const double v = n.getDouble(key, may_be_zero ? 0.0 : -kBig, may_be_zero ? max : kBig);
      if (!may_be_zero && !(v > 0.0)) n.fail(key, "must be > 0, got " + num(v));
      if (v > max) n.fail(key, "must be <= " + num(max) + ", got " + num(v));
      checkAtLeastOneTick(n, key, v, tick_s);
      field = v;
    });
  }
  static void checkAtLeastOneTick(const ConfigNode& n, const std::string& key, double v, double tick_s) {
    if (tick_s > 0.0 && v > 0.0 && v < tick_s * (1.0 - 1e-9))  // (the slack: decimal text of one tick)
      n.fail(key, num(v) + " s is shorter than one tick (" + num(tick_s) +
                      " s): durations are counted in whole ticks; give 0 or at least " + num(tick_s) + " s");
  }
  void abortLimits(AbortLimits& a) const {
    if (!n.has("abort")) return;
    pr.check(
        [&] {
          const ConfigNode c = n.child("abort");
          Reader r{c, pr, false, tick_s};
          r.positive("min_base_height_m", 2.0, a.min_base_height_m);
          r.positive("max_abs_roll_rad", M_PI, a.max_abs_roll_rad);
          r.positive("max_abs_pitch_rad", M_PI, a.max_abs_pitch_rad);
        },
        n.path().empty() ? "abort" : n.path() + ".abort");
  }
};

/// The tunable keys of a kind (present in the defaults file, optional in a mission).
void readTunables(const Reader& r, Phase& p) {
  r.duration("timeout_s", kMaxTime_s, false, p.timeout_s);
  r.abortLimits(p.abort);
  switch (p.kind) {
    case PhaseKind::kStand:
      r.positive("height_m", 1.0, p.stand.height_m);
      r.positive("height_tolerance_m", 0.5, p.stand.height_tolerance_m);
      r.positive("settle_speed_mps", kMaxSpeed_mps, p.stand.settle_speed_mps);
      r.duration("settle_time_s", kMaxTime_s, true, p.stand.settle_time_s);
      break;
    case PhaseKind::kApproach:
      r.number("standoff_m", 0.0, 10.0, p.walk_to.standoff_m);
      r.positive("speed_mps", kMaxSpeed_mps, p.walk_to.speed_mps);
      r.positive("position_tolerance_m", 1.0, p.walk_to.position_tolerance_m);
      r.positive("yaw_tolerance_rad", M_PI, p.walk_to.yaw_tolerance_rad);
      r.duration("max_observation_age_s", kMaxTime_s, true, p.max_observation_age_s);
      break;
    case PhaseKind::kGrasp:
      r.duration("max_observation_age_s", kMaxTime_s, true, p.max_observation_age_s);
      r.positive("reach_tolerance_m", 0.5, p.grasp.reach_tolerance_m);
      r.duration("close_time_s", kMaxTime_s, true, p.grasp.close_time_s);
      break;
    case PhaseKind::kLift:
      r.duration("lift_time_s", kMaxTime_s, false, p.lift.lift_time_s);
      r.positive("height_tolerance_m", 0.5, p.lift.height_tolerance_m);
      r.positive("arm_angle_tolerance_rad", M_PI, p.lift.arm_angle_tolerance_rad);
      break;
    case PhaseKind::kCarry:
      r.positive("speed_mps", kMaxSpeed_mps, p.walk_to.speed_mps);
      r.positive("position_tolerance_m", 1.0, p.walk_to.position_tolerance_m);
      r.positive("yaw_tolerance_rad", M_PI, p.walk_to.yaw_tolerance_rad);
      break;
    case PhaseKind::kPlace:
      r.number("surface_height_m", 0.0, 2.0, p.place.surface_height_m);
      r.duration("lower_time_s", kMaxTime_s, false, p.place.lower_time_s);
      r.positive("height_tolerance_m", 0.5, p.place.height_tolerance_m);
      break;
    case PhaseKind::kRelease:
      r.duration("open_time_s", kMaxTime_s, true, p.release.open_time_s);
      break;
    case PhaseKind::kOpenDoor:
      r.duration("max_observation_age_s", kMaxTime_s, true, p.max_observation_age_s);
      r.positive("angle_tolerance_rad", 1.0, p.door.angle_tolerance_rad);
      r.positive("handle_tolerance_rad", 1.0, p.door.handle_tolerance_rad);
      r.positive("reach_tolerance_m", 0.5, p.door.reach_tolerance_m);
      r.duration("close_time_s", kMaxTime_s, true, p.door.close_time_s);
      r.number("lever_grasp_along_m", 0.0, 1.0, p.door.lever_grasp_along_m);
      r.number("lever_grasp_standoff_m", 0.0, 0.5, p.door.lever_grasp_standoff_m);
      r.duration("turn_time_s", kMaxTime_s, false, p.door.turn_time_s);
      r.positive("crack_angle_rad", 1.0, p.door.crack_angle_rad);
      r.duration("crack_time_s", kMaxTime_s, false, p.door.crack_time_s);
      r.duration("release_time_s", kMaxTime_s, true, p.door.release_time_s);
      r.positive("push_distance_from_hinge_m", 5.0, p.door.push_distance_from_hinge_m);
      r.positive("push_height_m", 5.0, p.door.push_height_m);
      r.number("push_standoff_m", 0.0, 0.5, p.door.push_standoff_m);
      r.number("push_depth_m", 0.0, 0.1, p.door.push_depth_m);
      r.duration("push_time_s", kMaxTime_s, false, p.door.push_time_s);
      break;
    case PhaseKind::kWalk:
    case PhaseKind::kWait:
      break;
  }
}

/// The tick period and the checks against the configuration the mission runs with.
struct RunLimits {
  double tick_s = 0.0;
  MissionChecks checks;
};

RunLimits limitsOf(const MissionChecks& c) {
  if (!c.loco) throw Error("internal: MissionChecks without a locomotion configuration");
  return RunLimits{c.loco->tick_s, c};
}

/// A stand height the robot's legs cannot reach (MissionChecks::has_stand_reach).
/// Only a height that is otherwise valid (readTunables reports the rest).
void checkStandReach(const ConfigNode& n, const std::string& key, const MissionChecks& c) {
  if (!c.has_stand_reach || !n.has(key)) return;
  double height_m = 0.0;
  try {
    height_m = n.getDouble(key, 0.0, 1.0);
  } catch (const Error&) {
    return;
  }
  if (height_m < c.stand_min_height_m - 1e-9 || height_m > c.stand_max_height_m + 1e-9)
    n.fail(key, num(height_m) + " m is out of the legs' reach: the robot (" + c.robot_source + ") stands at " +
                    num(c.stand_min_height_m) + " to " + num(c.stand_max_height_m) + " m");
}

struct Defaults {
  MissionSafety safety;
  Phase phase[kNumPhaseKinds];
};

Defaults loadDefaults(const std::string& path, const MissionFileReader& read, const RunLimits& limits,
                      std::string& text) {
  const double tick_s = limits.tick_s;
  Problems pr;
  Defaults d;
  MissionFileText file = read(path);
  text = std::move(file.text);
  // Messages name the file as the reader does (a replay: the text stored in the log).
  ConfigNode root = ConfigNode::loadString(text, file.name.empty() ? path : file.name);  // bad syntax throws at once
  pr.check([&] {
    d.safety.max_consecutive_solver_failures =
        root.child("safety").getInt("max_consecutive_solver_failures", 1, 1000000);
  });
  AbortLimits global;
  pr.check([&] {
    const ConfigNode a = root.child("abort");
    Reader r{a, pr, true, tick_s};
    r.positive("min_base_height_m", 2.0, global.min_base_height_m);
    r.positive("max_abs_roll_rad", M_PI, global.max_abs_roll_rad);
    r.positive("max_abs_pitch_rad", M_PI, global.max_abs_pitch_rad);
  });
  pr.check([&] {
    const ConfigNode phases = root.child("phases");
    for (int k = 0; k < kNumPhaseKinds; ++k) {
      Phase& p = d.phase[k];
      p.kind = static_cast<PhaseKind>(k);
      p.abort = global;
      pr.check([&] {
        const ConfigNode n = phases.child(kKindNames[k]);
        readTunables(Reader{n, pr, true, tick_s}, p);
        if (p.kind == PhaseKind::kStand) pr.check([&] { checkStandReach(n, "height_m", limits.checks); });
      });
    }
  });
  pr.addUnknown(root);
  pr.throwIfAny();
  return d;
}

std::string boxList(const WorldConfig& w) {
  std::string s;
  for (const auto& b : w.boxes) s += (s.empty() ? "" : ", ") + b.name;
  return s.empty() ? "none" : s;
}

int findBox(const ConfigNode& n, const std::string& key, const WorldConfig& w) {
  const std::string name = n.getString(key);
  for (std::size_t i = 0; i < w.boxes.size(); ++i)
    if (w.boxes[i].name == name) return static_cast<int>(i);
  n.fail(key, "no object named '" + name + "' in the world (objects: " + boxList(w) + ")");
}

/// `pose: {position_xy_m: [x, y], yaw_rad: a}` (yaw optional).
void readPose(const ConfigNode& n, const std::string& key, Problems& pr, WalkToParams& w) {
  pr.check(
      [&] {
        const ConfigNode c = n.child(key);
        if (!c.isMap()) c.fail("", "expected a mapping with position_xy_m and optionally yaw_rad");
        pr.check([&] {
          const auto xy = c.getDoubleList("position_xy_m", 2, -kBig, kBig);
          w.pose.x_m = xy[0];
          w.pose.y_m = xy[1];
        });
        if (c.has("yaw_rad")) {
          w.pose_has_yaw = true;
          pr.check([&] { w.pose.yaw_rad = c.getDouble("yaw_rad", -M_PI, M_PI); });
        }
      },
      n.path() + "." + key);
  w.goal = GoalKind::kPose;
}

/// The keys that only a mission phase has (targets, objects, durations).
void readMissionOnly(const ConfigNode& n, Phase& p, const WorldConfig& world, const MissionBelief& belief,
                     bool world_ok, const RunLimits& limits, Problems& pr) {
  const double tick_s = limits.tick_s;
  auto exactlyOne = [&](const std::string& a, const std::string& b) {
    const bool ha = n.has(a), hb = n.has(b);
    if (ha && hb) {
      pr.add(n.where(b) + "give either '" + a + "' or '" + b + "', not both");
      pr.skipUnknownBelow(n.path() + "." + a);
      pr.skipUnknownBelow(n.path() + "." + b);
      return 0;
    }
    if (!ha && !hb) {
      pr.add(n.where("") + "missing required key: one of '" + a + "' or '" + b + "'");
      return 0;
    }
    return ha ? 1 : 2;
  };
  auto object = [&](const std::string& key, int& field) {
    if (!world_ok) {  // the world has its own problem; only the key's presence and type are checked
      pr.check([&] { n.getString(key); });
      return;
    }
    pr.check([&] { field = findBox(n, key, world); });
  };
  switch (p.kind) {
    case PhaseKind::kStand:
      break;
    case PhaseKind::kApproach: {
      const int which = exactlyOne("object", "pose");
      if (which == 1) {
        p.walk_to.goal = GoalKind::kObject;
        object("object", p.walk_to.object);
      } else if (which == 2) {
        readPose(n, "pose", pr, p.walk_to);
      }
      break;
    }
    case PhaseKind::kGrasp:
      object("object", p.grasp.object);
      break;
    case PhaseKind::kLift: {
      const int which = exactlyOne("height_m", "arm_angle_rad");
      if (which == 1) {
        Reader{n, pr, true}.positive("height_m", 2.0, p.lift.height_m);
      } else if (which == 2) {
        p.lift.by_arm_angle = true;
        pr.check([&] { p.lift.arm_angle_rad = n.getDouble("arm_angle_rad", -M_PI, M_PI); });
      }
      break;
    }
    case PhaseKind::kCarry: {
      const int which = exactlyOne("pose", "distance_m");
      if (which == 1) {
        readPose(n, "pose", pr, p.walk_to);
      } else if (which == 2) {
        p.walk_to.goal = GoalKind::kDistance;
        pr.check([&] { p.walk_to.distance_m = n.getDouble("distance_m", -100.0, 100.0); });
      }
      break;
    }
    case PhaseKind::kPlace:
    case PhaseKind::kRelease:
      break;
    case PhaseKind::kOpenDoor: {
      bool door_ok = false;
      pr.check([&] {
        const std::string name = n.getString("door");
        if (!world_ok) return;
        if (!world.door.enabled) n.fail("door", "the world has no door");
        if (name != world.door.name)
          n.fail("door", "no door named '" + name + "' in the world (door: " + world.door.name + ")");
        door_ok = true;
      });
      pr.check([&] {
        p.door.target_angle_rad = n.getDouble("target_angle_rad", -M_PI, M_PI);
        if (!(p.door.target_angle_rad > 0.0)) n.fail("target_angle_rad", "must be > 0 (the door opens to positive angles)");
        if (door_ok && p.door.target_angle_rad > world.door.open_limit_rad)
          n.fail("target_angle_rad", num(p.door.target_angle_rad) +
                                         " rad is past the door's hinge limit (open_limit_rad " +
                                         num(world.door.open_limit_rad) + " rad)");
      });
      // The default turn target: the handle's stop as the controller believes it.
      if (door_ok) p.door.handle_angle_rad = belief.door.model.handle_max_rad;
      if (n.has("handle_angle_rad")) {
        pr.check([&] {
          p.door.handle_angle_rad = n.getDouble("handle_angle_rad", -M_PI, M_PI);
          if (door_ok && (p.door.handle_angle_rad <= world.door.handle.latch_angle_rad ||
                          p.door.handle_angle_rad > world.door.handle.max_rad))
            n.fail("handle_angle_rad", "must lie in (latch_angle_rad " +
                                           num(world.door.handle.latch_angle_rad) + ", handle stop " +
                                           num(world.door.handle.max_rad) + "] rad");
        });
      }
      // One check each, so every problem is reported.
      const OpenDoorParams& d = p.door;
      pr.check([&] {
        if (door_ok && d.crack_angle_rad >= d.target_angle_rad)
          n.fail("crack_angle_rad", "must be below target_angle_rad (" + num(d.target_angle_rad) + " rad)");
      });
      pr.check([&] {
        if (door_ok && d.crack_angle_rad <= world.door.handle.relatch_door_angle_rad)
          n.fail("crack_angle_rad", "must exceed the door's relatch_door_angle_rad (" +
                                        num(world.door.handle.relatch_door_angle_rad) +
                                        " rad): the latch would catch the door again when the handle is let go");
      });
      pr.check([&] {
        if (door_ok && d.lever_grasp_along_m > world.door.handle.length_m)
          n.fail("lever_grasp_along_m", "must lie on the lever (length_m " + num(world.door.handle.length_m) + " m)");
      });
      pr.check([&] {
        if (door_ok && d.push_distance_from_hinge_m > world.door.width_m)
          n.fail("push_distance_from_hinge_m", "must lie on the door (width_m " + num(world.door.width_m) + " m)");
      });
      pr.check([&] {
        if (door_ok && (d.push_height_m < world.door.bottom_clearance_m ||
                        d.push_height_m > world.door.bottom_clearance_m + world.door.height_m))
          n.fail("push_height_m", "must lie on the door (bottom " + num(world.door.bottom_clearance_m) + " m, height " +
                                      num(world.door.height_m) + " m)");
      });
      break;
    }
    case PhaseKind::kWalk:
      pr.check([&] {
        p.timed.velocity = n.getVec3("velocity", -kMaxSpeed_mps * 2.0, kMaxSpeed_mps * 2.0);
        const LocomotionConfig* loco = limits.checks.loco;
        if (!loco) return;
        // The one command range of the walking controller (walk --vx has the same): it would clamp beyond.
        static const char* const kNames[3] = {"vx", "vy", "yaw rate"};
        for (int i = 0; i < 3; ++i) {
          const VelocityCommandLimit lim = velocityCommandLimit(*loco, loco->walking_gait, i, limits.checks.loco_source);
          const double v = p.timed.velocity[i];
          if (!(std::abs(v) <= lim.max))
            n.fail("velocity", std::string(kNames[i]) + " " + num(v) + " is outside [" +
                                   (lim.max > 0.0 ? num(-lim.max) : "0") + ", " + num(lim.max) + "] (" + lim.why + ")");
        }
      });
      [[fallthrough]];
    case PhaseKind::kWait:
      pr.check([&] {
        p.timed.duration_s = n.getDouble("duration_s", -kBig, kBig);
        if (!(p.timed.duration_s > 0.0)) n.fail("duration_s", "must be > 0");
        Reader::checkAtLeastOneTick(n, "duration_s", p.timed.duration_s, tick_s);
        if (p.timed.duration_s >= p.timeout_s)
          n.fail("duration_s", "must be shorter than the phase's timeout_s (" + num(p.timeout_s) +
                                   " s); set timeout_s");
      });
      break;
  }
}

std::uint64_t toTicks(double s, double tick_s, bool at_least_one) {
  const auto t = static_cast<std::uint64_t>(std::llround(s / tick_s));
  return (at_least_one && t == 0) ? 1 : t;
}

void convertTicks(Phase& p, double tick_s) {
  p.timeout_ticks = toTicks(p.timeout_s, tick_s, true);
  p.max_observation_age_ticks = toTicks(p.max_observation_age_s, tick_s, false);
  p.stand.settle_ticks = toTicks(p.stand.settle_time_s, tick_s, false);
  p.grasp.close_ticks = toTicks(p.grasp.close_time_s, tick_s, false);
  p.lift.lift_ticks = toTicks(p.lift.lift_time_s, tick_s, true);
  p.place.lower_ticks = toTicks(p.place.lower_time_s, tick_s, true);
  p.release.open_ticks = toTicks(p.release.open_time_s, tick_s, false);
  p.door.close_ticks = toTicks(p.door.close_time_s, tick_s, false);
  p.door.release_ticks = toTicks(p.door.release_time_s, tick_s, false);
  p.timed.duration_ticks = toTicks(p.timed.duration_s, tick_s, true);
}

/// Simulates the held object through the phase list: the order must work.
void checkOrder(const std::vector<Phase>& phases, const std::vector<ConfigNode>& nodes, const WorldConfig& world,
                Problems& pr) {
  int held = -1;
  int released_at = -1;  // phase index of the last release
  for (std::size_t i = 0; i < phases.size(); ++i) {
    const Phase& p = phases[i];
    const ConfigNode& n = nodes[i];
    const std::string kind = kKindNames[static_cast<int>(p.kind)];
    auto heldName = [&] { return held >= 0 && held < static_cast<int>(world.boxes.size()) ? world.boxes[held].name : "?"; };
    switch (p.kind) {
      case PhaseKind::kGrasp:
        if (held >= 0)
          pr.add(n.where("type") + "grasp while the gripper already holds '" + heldName() + "' (release it first)");
        held = p.grasp.object >= 0 ? p.grasp.object : 0;
        break;
      case PhaseKind::kLift:
      case PhaseKind::kCarry:
      case PhaseKind::kPlace:
      case PhaseKind::kRelease:
        if (held < 0)
          pr.add(n.where("type") + kind + " needs a held object, but " +
                 (released_at < 0 ? std::string("no grasp precedes it")
                                  : "the object was released in phases[" + std::to_string(released_at) + "]"));
        if (p.kind == PhaseKind::kRelease) {
          held = -1;
          released_at = static_cast<int>(i);
        }
        break;
      case PhaseKind::kOpenDoor:
        if (held >= 0) pr.add(n.where("type") + "open_door needs a free gripper, but it holds '" + heldName() + "'");
        break;
      case PhaseKind::kApproach:
        if (held >= 0 && p.walk_to.goal == GoalKind::kObject)
          pr.add(n.where("object") + "approach to an object while the gripper holds '" + heldName() + "'");
        break;
      default:
        break;
    }
  }
}

Mission parseMission(const ConfigNode& root, const std::vector<ConfigOverride>& world_overrides,
                     const std::vector<ConfigOverride>& applied, RunLimits limits, const MissionFileReader& read,
                     Problems& pr) {
  const double tick_s = limits.tick_s;
  Mission m;
  m.source = root.file();
  m.tick_s = tick_s;
  m.applied_overrides = applied;
  if (!(tick_s > 0.0) || !std::isfinite(tick_s)) pr.add(m.source + ": tick period must be > 0");
  pr.check([&] { m.name = root.getString("name"); });
  pr.check([&] { m.description = root.getString("description", ""); });

  // configs: the files the run reads.
  pr.check(
      [&] {
        const ConfigNode c = root.child("configs");
        pr.check([&] { m.configs.robot = c.getString("robot"); });
        pr.check([&] { m.configs.locomotion = c.getString("locomotion"); });
        pr.check([&] { m.configs.mpc = c.getString("mpc"); });
        pr.check([&] { m.configs.stand = c.getString("stand"); });
        pr.check([&] { m.configs.arm_driver = c.getString("arm_driver"); });
        pr.check([&] { m.configs.motor_dir = c.getString("motor_dir"); });
      },
      "configs");

  // phase defaults: a file (config/missions/phase_defaults.yaml in the shipped missions).
  Defaults defaults;
  bool defaults_ok = false;
  pr.check([&] {
    m.phase_defaults_source = root.getString("phase_defaults");
    std::string text;
    RunLimits defaults_limits = limits;
    if (!(tick_s > 0.0) || !std::isfinite(tick_s)) defaults_limits.tick_s = 0.0;
    defaults = loadDefaults(m.phase_defaults_source, read, defaults_limits, text);
    m.sources.push_back({"phase_defaults", m.phase_defaults_source, text});
    defaults_ok = true;
  });
  m.safety = defaults.safety;
  m.default_stand_height_m = defaults.phase[static_cast<int>(PhaseKind::kStand)].stand.height_m;

  // world: inline mapping or a path.
  bool world_ok = false;
  if (!root.has("world")) {
    pr.add(root.where("world") + "missing required key");
  } else {
    bool is_path = false;
    try {
      root.getString("world");
      is_path = true;
    } catch (const Error&) {
    }
    if (is_path) {
      pr.check([&] {
        m.world_source = root.getString("world");
        std::string text, name;
        try {
          MissionFileText file = read(m.world_source);
          text = std::move(file.text);
          name = file.name.empty() ? m.world_source : file.name;
        } catch (const Error&) {
          root.fail("world", "cannot open world file '" + m.world_source + "'");
        }
        // Messages name the file as the reader does (a replay: the text stored in the log).
        const ConfigNode w = ConfigNode::loadString(text, name, world_overrides);
        m.world = parseWorldConfig(w);
        w.finish();
        m.sources.push_back({"world", m.world_source, ConfigNode::textWithOverrides(text, m.world_source, world_overrides)});
        world_ok = true;
      });
    } else {
      m.world_source = m.source;
      world_ok = pr.check([&] { m.world = parseWorldConfig(root.child("world")); }, "world");
    }
  }

  // belief: optional, what the controller believes of the objects and the door
  // where it differs from the world (mission/belief.hpp); by default the world's numbers.
  if (world_ok) {
    m.belief = beliefFromWorld(m.world);
    if (root.has("belief")) pr.check([&] { applyBeliefSection(root.child("belief"), m.world, m.belief); }, "belief");
  } else {
    pr.skipUnknownBelow("belief");
  }

  // sensors: optional, the simulator's sensor profile and seed.
  if (root.has("sensors")) {
    pr.check(
        [&] {
          const ConfigNode s = root.child("sensors");
          pr.check([&] { m.sensors.profile = s.getString("profile", m.sensors.profile); });
          pr.check([&] { m.sensors.seed = s.getInt("seed", 0, 2147483647, m.sensors.seed); });
        },
        "sensors");
  }

  // faults: optional, arm bus endpoints.
  if (root.has("faults")) {
    pr.check(
        [&] {
          const ConfigNode f = root.child("faults");
          const ConfigNode bus = f.child("arm_bus");
          if (bus.has("controller")) {
            m.faults.arm_controller_set = true;
            pr.check([&] { m.faults.arm_controller = loadCanEndpointFaults(bus.child("controller")); },
                     "faults.arm_bus.controller");
          }
          if (bus.has("motor")) {
            m.faults.arm_motor_set = true;
            pr.check([&] { m.faults.arm_motor = loadCanEndpointFaults(bus.child("motor")); },
                     "faults.arm_bus.motor");
          }
        },
        "faults");
  }

  // phases.
  std::vector<ConfigNode> nodes;
  bool phases_ok = false;
  pr.check(
      [&] {
        const ConfigNode list = root.child("phases");
        if (!list.isSequence()) list.fail("", "expected a list of phases");
        const auto elems = list.elements();
        if (elems.empty()) list.fail("", "a mission needs at least one phase");
        if (static_cast<int>(elems.size()) > kMaxMissionPhases)
          list.fail("", "at most " + std::to_string(kMaxMissionPhases) + " phases");
        phases_ok = true;
        for (const ConfigNode& n : elems) {
          Phase p;
          p.line = n.line();
          bool kind_ok = false;
          pr.check([&] {
            if (!n.isMap()) n.fail("", "expected a mapping with 'type:' and the phase's keys");
            const std::string type = n.getString("type");
            for (int k = 0; k < kNumPhaseKinds; ++k)
              if (type == kKindNames[k]) {
                p = defaults.phase[k];
                p.line = n.line();
                kind_ok = true;
              }
            if (!kind_ok) {
              std::string all;
              for (const char* k : kKindNames) all += (all.empty() ? "" : ", ") + std::string(k);
              n.fail("type", "unknown phase '" + type + "' (phases: " + all + ")");
            }
          }, n.path());
          if (!kind_ok) {
            phases_ok = false;
            continue;
          }
          p.name = kKindNames[static_cast<int>(p.kind)];
          pr.check([&] { p.name = n.getString("name", p.name); });
          if (defaults_ok) {
            readTunables(Reader{n, pr, false, tick_s}, p);
            if (p.kind == PhaseKind::kStand) pr.check([&] { checkStandReach(n, "height_m", limits.checks); });
            if (limits.checks.loco_source.empty()) limits.checks.loco_source = m.configs.locomotion;
            readMissionOnly(n, p, m.world, m.belief, world_ok, limits, pr);
          } else {
            pr.skipUnknownBelow(n.path());
          }
          convertTicks(p, tick_s > 0.0 ? tick_s : 1.0);
          m.phases.push_back(p);
          nodes.push_back(n);
        }
      },
      "phases");
  if (phases_ok && world_ok && defaults_ok) checkOrder(m.phases, nodes, m.world, pr);
  return m;
}

std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::string cur;
  for (char c : text) {
    if (c == '\n') {
      lines.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) lines.push_back(cur);
  return lines;
}

std::string readFromDisk(const std::string& path) {
  return readInputFile(path, kMaxConfigFileBytes, "configuration file");
}

MissionFileText readMissionFileFromDisk(const std::string& path) { return MissionFileText(readFromDisk(path)); }

/// Loads the mission `text` (named `source_name`) with the overrides applied.
Mission loadWith(const std::string& text, const std::string& source_name, const std::vector<ConfigOverride>& overrides,
                 const RunLimits& limits, const MissionFileReader& read) {
  const auto open = [&](const std::vector<ConfigOverride>& ov) { return ConfigNode::loadString(text, source_name, ov); };
  // Overrides for referenced config files stay with the mission; a world
  // given as a path takes the world.* overrides itself.
  const std::vector<ConfigOverride> own = overridesNotUnder(overrides, missionConfigFileKeys());
  const std::vector<ConfigOverride> not_world = overridesNotUnder(own, {"world"});
  std::optional<ConfigNode> root;
  std::vector<ConfigOverride> world_ov;
  std::string effective_text;
  try {
    bool world_is_path = false;
    {
      const ConfigNode peek = open(not_world);
      try {
        if (peek.has("world")) {
          peek.getString("world");
          world_is_path = true;
        }
      } catch (const Error&) {  // an inline mapping
      }
    }
    if (world_is_path) world_ov = overridesUnder(own, "world");
    root.emplace(open(world_is_path ? not_world : own));
    effective_text = ConfigNode::textWithOverrides(text, source_name, world_is_path ? not_world : own);
  } catch (const Error& e) {  // syntax error or impossible override paths: nothing else is meaningful
    throw MissionError(splitLines(e.what()));
  }
  Problems pr;
  Mission m = parseMission(*root, world_ov, own, limits, read, pr);
  m.sources.insert(m.sources.begin(), MissionSourceText{"mission", source_name, effective_text});
  for (const auto& key : missionConfigFileKeys()) {
    auto ov = overridesUnder(overrides, key);
    if (!ov.empty()) m.config_overrides.emplace_back(key, ov);
  }
  pr.addUnknown(*root);
  pr.throwIfAny();
  return m;
}

}  // namespace

EnumNames enumNames(PhaseKind) { return enumNamesOf<PhaseKind::kWait>(kKindNames); }

const char* phaseKindName(PhaseKind kind) { return enumNames(kind).nameOr(static_cast<int>(kind), "unknown"); }

const std::vector<std::string>& missionConfigFileKeys() {
  static const std::vector<std::string> keys = {"robot", "locomotion", "mpc", "stand", "arm_driver"};
  return keys;
}

MissionError::MissionError(std::vector<std::string> problems)
    : Error([&] {
        std::string s;
        for (const auto& p : problems) s += (s.empty() ? "" : "\n") + p;
        return s;
      }()),
      problems_(std::move(problems)) {}

Mission loadMission(const std::string& path, const std::vector<ConfigOverride>& overrides, double tick_s) {
  std::string text;
  try {
    text = readFromDisk(path);
  } catch (const Error& e) {
    throw MissionError(splitLines(e.what()));
  }
  return loadWith(text, path, overrides, RunLimits{tick_s, {}}, readMissionFileFromDisk);
}

Mission loadMission(const std::string& path, const std::vector<ConfigOverride>& overrides,
                    const MissionChecks& checks) {
  std::string text;
  try {
    text = readFromDisk(path);
  } catch (const Error& e) {
    throw MissionError(splitLines(e.what()));
  }
  return loadWith(text, path, overrides, limitsOf(checks), readMissionFileFromDisk);
}

Mission loadMissionFromString(const std::string& text, const std::string& source_name,
                              const std::vector<ConfigOverride>& overrides, double tick_s) {
  return loadWith(text, source_name, overrides, RunLimits{tick_s, {}}, readMissionFileFromDisk);
}

Mission loadMissionFromString(const std::string& text, const std::string& source_name,
                              const std::vector<ConfigOverride>& overrides, double tick_s,
                              const MissionFileReader& read) {
  return loadWith(text, source_name, overrides, RunLimits{tick_s, {}}, read);
}

Mission loadMissionFromString(const std::string& text, const std::string& source_name,
                              const std::vector<ConfigOverride>& overrides, const MissionChecks& checks,
                              const MissionFileReader& read) {
  return loadWith(text, source_name, overrides, limitsOf(checks), read);
}

MissionConfigFiles loadMissionConfigFiles(const std::string& path, const std::vector<ConfigOverride>& overrides,
                                          bool files_must_exist) {
  Problems pr;
  MissionConfigFiles files;
  pr.check([&] {
    // Only `configs.*` overrides can change this section (a world.* one may be meant for a world file).
    std::vector<ConfigOverride> own;
    for (const ConfigOverride& o : overrides)
      if (o.path.rfind("configs.", 0) == 0) own.push_back(o);
    const ConfigNode root = ConfigNode::loadFile(path, own);
    const ConfigNode c = root.child("configs");
    // Every file the section names must be there, also one this run does not read
    // (stand): the mission claims to run with it. Named at the mission's key.
    const auto file = [&](const std::string& key, std::string& field) {
      pr.check([&] {
        field = c.getString(key);
        if (!files_must_exist) return;
        try {
          checkInputFile(field, kMaxConfigFileBytes, "configuration file");
        } catch (const Error& e) {
          c.fail(key, e.what());
        }
      });
    };
    file("robot", files.robot);
    file("locomotion", files.locomotion);
    file("mpc", files.mpc);
    file("stand", files.stand);
    file("arm_driver", files.arm_driver);
    pr.check([&] {
      files.motor_dir = c.getString("motor_dir");
      if (!files_must_exist) return;
      std::error_code ec;
      if (!std::filesystem::is_directory(files.motor_dir, ec))
        c.fail("motor_dir", "'" + files.motor_dir + "' is not a folder (the motor models)");
    });
  });
  pr.throwIfAny();
  return files;
}

}  // namespace locoman
