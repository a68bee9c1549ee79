#pragma once
/// @file
/// `locoman export LOG --mcap FILE`: a run as MCAP (replay/mcap_writer.hpp)
/// that Foxglove and PlotJuggler open. JSON messages with JSON-schema
/// channels, both generated from the records' visit() descriptions (a field
/// added to a record appears in the file with no change here):
///  - /locoman/input   every input field (CycleInput), nested as in the record
///  - /locoman/output  every output field, diagnostics included (CycleOutput)
///  - /locoman/events  foxglove.Log: each phase change; a mission's status
///    changes (failed / aborted as errors, with the stop reason), sub-phases
///    and safe stops; the first replayed output that differs from the log
///  - /locoman/can     every CAN frame received (in.can_rx) and sent (out.can_tx), each
///    cycle whatever `every` is: {"direction": "rx"|"tx", "frame": {...}}
///  - /tf              foxglove.FrameTransforms: world -> base (the trunk from
///    the truth record, or the controller's estimate where the log has none),
///    base -> the legs' hip, thigh, calf and foot frames (replay/mcap_scene.hpp)
///  - /locoman/scene   foxglove.SceneUpdate: the robot's links, the boxes and
///    the door as cubes (the truth's poses, else the last measurement)
/// Times are the cycle's tick x 1 ms (log_time = publish_time, in ns).
/// Input, output, truth, /tf and the scene are written every `every` cycles (1: all); events and CAN frames always.

#include <cstdint>
#include <iosfwd>
#include <string>

#include "locoman/core/field_visitor.hpp"
#include "locoman/replay/mcap_scene.hpp"
#include "locoman/replay/mcap_writer.hpp"
#include "locoman/replay/replay_session.hpp"

namespace locoman::replay {

struct McapStats {
  std::uint64_t cycles = 0;    ///< cycles replayed
  std::uint64_t records = 0;   ///< input, output and truth messages
  std::uint64_t transforms = 0;  ///< /tf messages
  std::uint64_t scenes = 0;      ///< /locoman/scene messages
  std::uint64_t frames = 0;      ///< /locoman/can messages
  std::uint64_t events = 0;    ///< /locoman/events messages
  std::uint64_t divergent_cycles = 0;
  std::vector<McapWriter::ChannelCount> channels;  ///< every channel: topic, schema, messages
};

McapStats exportMcap(ReplaySession& session, std::ostream& out, std::uint64_t every, const McapSceneModel& scene = {});

/// A record as JSON (`schema` false: its values; objects for groups, arrays
/// for indexed fields and lists) or as the JSON schema of such messages
/// (`schema` true: types, a list's element once). Enums are their number
/// plus "NAME_name": the value's name.
template <typename Visit>
std::string recordJson(bool schema, Visit&& visit_record);

class JsonRecordVisitor final : public FieldVisitor {
 public:
  explicit JsonRecordVisitor(bool schema);
  /// The text, closed (call once, at the end).
  std::string text();
  bool wantsListSchema() const override { return schema_; }
  void field(FieldName n, bool& x) override { scalar(n, x ? "true" : "false", "boolean"); }
  void field(FieldName n, std::uint8_t& x) override { scalar(n, std::to_string(x), "integer"); }
  void field(FieldName n, std::int32_t& x) override { scalar(n, std::to_string(x), "integer"); }
  void field(FieldName n, std::uint32_t& x) override { scalar(n, std::to_string(x), "integer"); }
  void field(FieldName n, std::uint64_t& x) override { scalar(n, std::to_string(x), "integer"); }
  void field(FieldName n, double& x) override;
  void enumField(FieldName n, std::int32_t& x, const EnumNames& names) override;
  void beginGroup(FieldName n) override;
  void endGroup() override;
  std::size_t listSize(FieldName n, std::size_t size, std::size_t capacity) override;

 private:
  struct Level {
    bool first = true;
    std::string array;  ///< the name of the array open at this level, or empty
    bool first_in_array = true;
  };
  /// Writes the key (and opens or continues an array) for `n`; false: skipped (schema: an element past the first).
  bool key(FieldName n);
  void closeArray();
  void scalar(FieldName n, const std::string& value, const char* type);
  bool schema_;
  std::string out_;
  std::vector<Level> levels_;
  int skip_ = 0;  ///< schema: inside an array element past the first
};

template <typename Visit>
std::string recordJson(bool schema, Visit&& visit_record) {
  JsonRecordVisitor v(schema);
  visit_record(v);
  return v.text();
}

}  // namespace locoman::replay
