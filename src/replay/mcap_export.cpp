#include "locoman/replay/mcap_export.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <ostream>

#include "locoman/core/json_writer.hpp"
#include "locoman/config/robot_config.hpp"
#include "locoman/core/tick.hpp"
#include "locoman/mission/mission_state_machine.hpp"
#include "locoman/replay/mcap_writer.hpp"
#include "locoman/replay/run_log_writer.hpp"

namespace locoman::replay {

JsonRecordVisitor::JsonRecordVisitor(bool schema) : schema_(schema) {
  out_ = schema_ ? R"({"type":"object","properties":{)" : "{";
  levels_.emplace_back();
}

std::string JsonRecordVisitor::text() {
  closeArray();
  out_ += schema_ ? "}}" : "}";
  return out_;
}

void JsonRecordVisitor::closeArray() {
  Level& l = levels_.back();
  if (l.array.empty()) return;
  out_ += schema_ ? "}" : "]";  // schema: the end of {"type":"array","items":...}
  l.array.clear();
}

bool JsonRecordVisitor::key(FieldName n) {
  if (skip_ > 0) return false;
  Level& l = levels_.back();
  const bool element = n.index >= 0 || n.index == kAnyListIndex;
  if (!element) {
    closeArray();
    if (!l.first) out_ += ',';
    l.first = false;
    out_ += jsonString(n.name) + ":";
    return true;
  }
  if (l.array != n.name) {
    closeArray();
    if (!l.first) out_ += ',';
    l.first = false;
    out_ += jsonString(n.name) + (schema_ ? R"(:{"type":"array","items":)" : ":[");
    l.array = n.name;
    l.first_in_array = true;
  } else if (schema_) {
    return false;  // the items' schema is the first element's
  }
  if (!l.first_in_array) out_ += ',';
  l.first_in_array = false;
  return true;
}

void JsonRecordVisitor::scalar(FieldName n, const std::string& value, const char* type) {
  if (!key(n)) return;
  out_ += schema_ ? std::string(R"({"type":")") + type + "\"}" : value;
}

void JsonRecordVisitor::field(FieldName n, double& x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  scalar(n, std::isfinite(x) ? std::string(buf) : std::string("null"), "number");
}

void JsonRecordVisitor::enumField(FieldName n, std::int32_t& x, const EnumNames& names) {
  scalar(n, std::to_string(x), "integer");
  if (n.index >= 0 || n.index == kAnyListIndex || skip_ > 0) return;  // names of a scalar enum only
  const std::string name_key = std::string(n.name) + "_name";
  const char* name = names.name(x);
  scalar(FieldName{name_key.c_str()}, jsonString(name ? name : ""), "string");
}

void JsonRecordVisitor::beginGroup(FieldName n) {
  if (!key(n)) {
    ++skip_;
    return;
  }
  out_ += schema_ ? R"({"type":"object","properties":{)" : "{";
  levels_.emplace_back();
}

void JsonRecordVisitor::endGroup() {
  if (skip_ > 0) {
    --skip_;
    return;
  }
  closeArray();
  out_ += schema_ ? "}}" : "}";
  levels_.pop_back();
}

std::size_t JsonRecordVisitor::listSize(FieldName n, std::size_t size, std::size_t) {
  // An empty list is an empty array (its elements, when there are some, open it); a schema
  // gets one element (wantsListSchema).
  if (!schema_ && size == 0 && key(FieldName{n.name})) out_ += "[]";
  return size;
}

namespace {

const char* const kLogSchema =
    R"({"title":"foxglove.Log","type":"object","properties":{"timestamp":{"type":"object","properties":)"
    R"({"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0}}},"level":{"type":"integer"},)"
    R"("message":{"type":"string"},"name":{"type":"string"},"file":{"type":"string"},"line":{"type":"integer"}}})";

std::uint64_t timeNs(std::uint64_t tick) { return tick * static_cast<std::uint64_t>(kTickNs); }

std::string logMessage(std::uint64_t tick, int level, const std::string& text) {
  return R"({"timestamp":)" + mcapTime(timeNs(tick)) + R"(,"level":)" + std::to_string(level) + R"(,"message":)" +
         jsonString(text) + R"(,"name":"locoman","file":"","line":0})";
}

constexpr std::size_t kObjects = static_cast<std::size_t>(kMaxObservedObjects);
constexpr std::array<double, 4> kBoxRgba{0.85, 0.55, 0.2, 1.0};

/// The robot model of the log's header (its "robot" config), or none.
std::unique_ptr<RobotModel> headerRobotModel(const LogHeader& h) {
  if (!h.hasFile("robot")) return nullptr;
  const LogConfigFile& f = h.file("robot");
  return std::make_unique<RobotModel>(loadRobotConfigFromString(f.text, f.name()));
}

/// What the scene shows of the world: the truth when the log has it, else the last measurement
/// the controller got (objects and door), kept until the next one.
struct WorldView {
  std::array<bool, kObjects> seen{};
  std::array<Vec3, kObjects> position{};
  std::array<Quat, kObjects> orientation{};
  bool door_seen = false;
  double door_rad = 0.0, handle_rad = 0.0;

  void update(const CycleInput& in, const SimTruth& truth) {
    for (std::size_t i = 0; i < kObjects; ++i) {
      if (truth.valid && truth.objects[i].valid) {
        set(i, truth.objects[i].position_m, truth.objects[i].orientation);
      } else if (!truth.valid && in.objects[i].valid && in.objects[i].index >= 0 &&
                 in.objects[i].index < kMaxObservedObjects) {
        set(static_cast<std::size_t>(in.objects[i].index), in.objects[i].position_m, in.objects[i].orientation);
      }
    }
    if (truth.valid && truth.door.valid) {
      door_seen = true;
      door_rad = truth.door.angle_rad;
      handle_rad = truth.door.handle_angle_rad;
    } else if (!truth.valid && in.door.valid) {
      door_seen = true;
      door_rad = in.door.angle_rad;
      handle_rad = in.door.handle_angle_rad;
    }
  }
  void set(std::size_t i, const Vec3& p, const Quat& q) {
    seen[i] = true;
    position[i] = p;
    orientation[i] = q;
  }
  std::vector<McapCube> cubes(const McapSceneModel& m) const {
    std::vector<McapCube> r;
    for (std::size_t i = 0; i < kObjects; ++i) {
      if (!seen[i]) continue;
      McapCube c;
      c.id = "box." + (i < m.box_name.size() && !m.box_name[i].empty() ? m.box_name[i] : std::to_string(i));
      c.centre_m = position[i];
      c.orientation = orientation[i];
      c.size_m = i < m.box_size_m.size() ? m.box_size_m[i] : Vec3::Constant(0.1);
      c.rgba = kBoxRgba;
      r.push_back(c);
    }
    if (door_seen && m.door_parts)
      for (McapCube& c : m.door_parts(door_rad, handle_rad)) r.push_back(std::move(c));
    return r;
  }
};

}  // namespace

McapStats exportMcap(ReplaySession& s, std::ostream& out, std::uint64_t every, const McapSceneModel& scene) {
  if (every == 0) every = 1;
  McapStats st;
  McapWriter w(out, "", buildId());
  const std::string in_schema =
      recordJson(true, [](FieldVisitor& v) { CycleInput x{}; visit(v, x); });
  const std::string out_schema =
      recordJson(true, [](FieldVisitor& v) { CycleOutput x{}; visit(v, x); });
  const auto meta = std::vector<std::pair<std::string, std::string>>{{"source", s.log().path()}};
  const std::uint16_t in_ch = w.addChannel(w.addSchema("locoman.CycleInput", "jsonschema", in_schema),
                                           "/locoman/input", "json", meta);
  const std::uint16_t out_ch = w.addChannel(w.addSchema("locoman.CycleOutput", "jsonschema", out_schema),
                                            "/locoman/output", "json", meta);
  const std::string truth_schema =
      recordJson(true, [](FieldVisitor& v) { SimTruth x{}; visit(v, x); });
  const std::uint16_t truth_ch = w.addChannel(w.addSchema("locoman.SimTruth", "jsonschema", truth_schema),
                                              "/locoman/truth", "json", meta);
  const std::uint16_t ev_ch =
      w.addChannel(w.addSchema("foxglove.Log", "jsonschema", kLogSchema), "/locoman/events", "json", meta);
  const std::uint16_t tf_ch = w.addChannel(w.addSchema("foxglove.FrameTransforms", "jsonschema", frameTransformsSchema()),
                                           "/tf", "json", meta);
  const std::uint16_t scene_ch = w.addChannel(w.addSchema("foxglove.SceneUpdate", "jsonschema", sceneUpdateSchema()),
                                              "/locoman/scene", "json", meta);
  const std::unique_ptr<RobotModel> model = headerRobotModel(s.header());
  WorldView world;
  const std::string frame_schema = recordJson(true, [](FieldVisitor& v) { CanFrame f{}; visit(v, f); });
  const std::uint16_t can_ch = w.addChannel(
      w.addSchema("locoman.CanFrame", "jsonschema",
                  R"({"type":"object","properties":{"direction":{"type":"string","enum":["rx","tx"]},"frame":)" +
                      frame_schema + "}}"),
      "/locoman/can", "json", meta);
  int phase = -1;
  MissionDiagnostics mission;  // the last cycle's, for the mission's events
  std::uint64_t first = 0;
  while (s.step()) {
    if (st.cycles++ == 0) first = s.cycle();
    const std::uint64_t t = timeNs(s.cycle());
    if ((s.cycle() - first) % every == 0) {
      w.message(in_ch, t, recordJson(false, [&](FieldVisitor& v) { visit(v, asMutable(s.input())); }));
      w.message(out_ch, t, recordJson(false, [&](FieldVisitor& v) { visit(v, asMutable(s.output())); }));
      st.records += 2;
      if (s.truth().valid) {
        w.message(truth_ch, t, recordJson(false, [&](FieldVisitor& v) { visit(v, asMutable(s.truth())); }));
        ++st.records;
      }
    }
    world.update(s.input(), s.truth());
    if ((s.cycle() - first) % every == 0) {
      // The trunk from the truth, or the controller's estimate where the log has no truth (hardware).
      const EstimationDiagnostics& est = s.output().diag.estimation;
      BasePose base;
      bool have_base = true;
      if (s.truth().valid) base = {s.truth().base.position_m, s.truth().base.rpy_rad};
      else if (est.valid) base = {est.position_m, est.rpy_rad};
      else have_base = false;
      if (have_base) {
        w.message(tf_ch, t, frameTransformsJson(t, model.get(), base, s.input().q_rad));
        ++st.transforms;
      }
      w.message(scene_ch, t, sceneUpdateJson(t, model.get(), world.cubes(scene)));
      ++st.scenes;
    }
    // Every CAN frame, received then sent (as `export --candump` orders them).
    for (const auto& [dir, list] : {std::make_pair("rx", &s.input().can_rx), std::make_pair("tx", &s.output().can_tx)})
      for (const CanFrame& f : *list) {
        w.message(can_ch, t, std::string(R"({"direction":")") + dir + R"(","frame":)" +
                                 recordJson(false, [&](FieldVisitor& v) { visit(v, asMutable(f)); }) + "}");
        ++st.frames;
      }
    if (s.output().phase != phase) {
      phase = s.output().phase;
      w.message(ev_ch, t, logMessage(s.cycle(), 2, "phase " + s.kind().phaseName(phase) + " (index " +
                                                       std::to_string(phase) + ") from cycle " +
                                                       std::to_string(s.cycle())));
      ++st.events;
    }
    // The mission's own events (a mission run's diagnostics; constant in other runs): its status
    // (a failure with the state's stop reason, an error), the sub-phases, a safe stop.
    const MissionDiagnostics& md = s.output().diag.mission;
    if (st.cycles > 1) {
      const auto named = [](const EnumNames& names, std::int32_t v) {
        const char* n = names.name(v);
        return n ? std::string(n) : std::to_string(v);
      };
      if (md.status != mission.status) {
        std::string text = "mission " + named(enumNames(MissionStatus{}), md.status) + " at cycle " +
                           std::to_string(s.cycle());
        FieldValue reason;
        if (s.lookup("state.mission.stop_reason", reason) && reason.name()) text += " (" + std::string(reason.name()) + ")";
        const bool bad = md.status == static_cast<std::int32_t>(MissionStatus::kFailed) ||
                         md.status == static_cast<std::int32_t>(MissionStatus::kAborted);
        w.message(ev_ch, t, logMessage(s.cycle(), bad ? 4 : 2, text));
        ++st.events;
      }
      if (md.sub_phase != mission.sub_phase) {
        w.message(ev_ch, t, logMessage(s.cycle(), 1, "sub-phase " + named(enumNames(SubPhase{}), md.sub_phase) +
                                                         " from cycle " + std::to_string(s.cycle())));
        ++st.events;
      }
      if (md.safe_stop != mission.safe_stop) {
        w.message(ev_ch, t, logMessage(s.cycle(), 3, "safe stop " + named(enumNames(SafeStopKind{}), md.safe_stop) +
                                                         " from cycle " + std::to_string(s.cycle())));
        ++st.events;
      }
    }
    mission = md;
    if (!s.outputMatches() && st.divergent_cycles++ == 0) {
      w.message(ev_ch, t, logMessage(s.cycle(), 4, "the replayed output differs from the log from cycle " +
                                                         std::to_string(s.cycle())));
      ++st.events;
    }
  }
  w.finish();
  st.channels = w.channelCounts();
  return st;
}

}  // namespace locoman::replay
