#include "locoman/replay/mcap_export.hpp"

#include <cmath>
#include <cstdio>
#include <ostream>

#include "locoman/core/json_writer.hpp"
#include "locoman/core/rotation.hpp"
#include "locoman/core/tick.hpp"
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

const char* const kTimeSchema =
    R"({"type":"object","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0}}})";
std::string vectorSchema(const char* names) {
  std::string s = R"({"type":"object","properties":{)";
  for (const char* c = names; *c; ++c) s += std::string(c == names ? "" : ",") + "\"" + *c + R"(":{"type":"number"})";
  return s + "}}";
}
const std::string kFrameTransformsSchema =
    std::string(R"({"title":"foxglove.FrameTransforms","type":"object","properties":{"transforms":{"type":"array",)") +
    R"("items":{"title":"foxglove.FrameTransform","type":"object","properties":{"timestamp":)" + kTimeSchema +
    R"(,"parent_frame_id":{"type":"string"},"child_frame_id":{"type":"string"},"translation":)" + vectorSchema("xyz") +
    R"(,"rotation":)" + vectorSchema("xyzw") + "}}}}}";

std::uint64_t timeNs(std::uint64_t tick) { return tick * static_cast<std::uint64_t>(kTickNs); }

std::string logMessage(std::uint64_t tick, int level, const std::string& text) {
  const std::uint64_t ns = timeNs(tick);
  return R"({"timestamp":{"sec":)" + std::to_string(ns / 1000000000u) + R"(,"nsec":)" +
         std::to_string(ns % 1000000000u) + R"(},"level":)" + std::to_string(level) + R"(,"message":)" +
         jsonString(text) + R"(,"name":"locoman","file":"","line":0})";
}

std::string stamp(std::uint64_t tick) {
  const std::uint64_t ns = timeNs(tick);
  return R"({"sec":)" + std::to_string(ns / 1000000000u) + R"(,"nsec":)" + std::to_string(ns % 1000000000u) + "}";
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return std::isfinite(v) ? buf : "null";
}

/// The trunk's pose in the simulator's truth record, world -> base (REP-103); none without truth.
std::string baseTransform(std::uint64_t tick, const BaseStateEstimate& b) {
  const Quat q = quaternionFromEuler(b.rpy_rad);
  return R"({"transforms":[{"timestamp":)" + stamp(tick) + R"(,"parent_frame_id":"world","child_frame_id":"base",)" +
         R"("translation":{"x":)" + number(b.position_m.x()) + R"(,"y":)" + number(b.position_m.y()) + R"(,"z":)" +
         number(b.position_m.z()) + R"(},"rotation":{"x":)" + number(q.x()) + R"(,"y":)" + number(q.y()) + R"(,"z":)" +
         number(q.z()) + R"(,"w":)" + number(q.w()) + "}}]}";
}

}  // namespace

McapStats exportMcap(ReplaySession& s, std::ostream& out, std::uint64_t every) {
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
  const std::uint16_t tf_ch = w.addChannel(w.addSchema("foxglove.FrameTransforms", "jsonschema", kFrameTransformsSchema),
                                           "/tf", "json", meta);
  const std::string frame_schema = recordJson(true, [](FieldVisitor& v) { CanFrame f{}; visit(v, f); });
  const std::uint16_t can_ch = w.addChannel(
      w.addSchema("locoman.CanFrame", "jsonschema",
                  R"({"type":"object","properties":{"direction":{"type":"string","enum":["rx","tx"]},"frame":)" +
                      frame_schema + "}}"),
      "/locoman/can", "json", meta);
  int phase = -1;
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
        w.message(tf_ch, t, baseTransform(s.cycle(), s.truth().base));
        ++st.records;
        ++st.transforms;
      }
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
    if (!s.outputMatches() && st.divergent_cycles++ == 0) {
      w.message(ev_ch, t, logMessage(s.cycle(), 4, "the replayed output differs from the log from cycle " +
                                                         std::to_string(s.cycle())));
      ++st.events;
    }
  }
  w.finish();
  return st;
}

}  // namespace locoman::replay
