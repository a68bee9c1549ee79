// locoman export: a run log as CSV (every field of every cycle) or candump.

#include <iostream>
#include <sstream>
#include <vector>
#include <string>

#include "args.hpp"
#include "commands.hpp"
#include "locoman/can/candump.hpp"
#include "locoman/config/world_config.hpp"
#include "locoman/core/tick.hpp"
#include "locoman/mission/mission.hpp"
#include "locoman/core/error.hpp"
#include "locoman/replay/debugger.hpp"
#include "locoman/replay/log_export.hpp"
#include "locoman/replay/mcap_export.hpp"
#include "locoman/runtime/output_dir.hpp"
#include "run_log_support.hpp"
#include "sim/door_geometry.hpp"

namespace locoman::cli {

namespace {

/// --trace: the debugger's trace (replay/debugger.hpp) of the given paths into FILE.
int exportTrace(replay::ReplaySession& session, const Args& args, const std::string& file, const std::string& log_path) {
  if (args.get("csv").empty()) throw Error("--trace goes with --csv FILE");
  std::ostringstream messages;
  replay::Debugger dbg(session, messages);
  std::vector<std::string> paths;
  std::string cur;
  for (const char c : args.get("trace") + ",") {
    if (c != ',') {
      cur += c;
      continue;
    }
    if (!cur.empty()) paths.push_back(cur);
    cur.clear();
  }
  const replay::RunLogReader& log = session.log();
  const std::uint64_t from = args.get("from").empty() ? log.firstCycle() : dbg.parseCycle(args.get("from"), "--from");
  const std::uint64_t to = args.get("to").empty() ? log.lastCycle() : dbg.parseCycle(args.get("to"), "--to");
  if (from > to) throw Error("--from " + std::to_string(from) + " is after --to " + std::to_string(to));
  for (const std::string& p : paths)
    if (dbg.resolve(p).empty()) throw Error("--trace: no field '" + replay::clipEcho(p) + "' (`replay LOG --exec fields` lists them)");
  AtomicFile out(file, {log_path}, "--csv ");
  const std::uint64_t rows = dbg.traceTo(paths, from, to, out.stream());
  out.commit();
  std::cout << "export: " << rows << " cycles, " << paths.size() << " paths -> " << file << "\n";
  if (dbg.diverged()) {
    std::cerr << "locoman export: warning: the replayed output differs from the log from cycle " << dbg.divergentCycle()
              << " (run replay --verify)\n";
    return 1;
  }
  return 0;
}

/// The scene's world from the log's "world" config: the boxes' sizes and the door's parts, placed by
/// the simulator's door geometry (sim/door_geometry.hpp), so Foxglove draws the door the run simulated.
replay::McapSceneModel mcapScene(const replay::LogHeader& header) {
  replay::McapSceneModel m;
  // A mission's world: its own section or the world file it names, both from the header (as a
  // replay reads them, replay/controller_registry.cpp). Other runs' worlds hold no boxes or door.
  if (header.controller != "mission" || !header.hasFile("mission")) return m;
  const MissionFileReader from_header = [&header](const std::string& path) -> MissionFileText {
    for (const replay::LogConfigFile& f : header.files)
      if ((f.role == "world" || f.role == "phase_defaults") && f.path == path) return MissionFileText(f.text, f.name());
    throw Error("the log header holds no world or phase_defaults text for '" + path + "'");
  };
  const replay::LogConfigFile& mf = header.file("mission");
  const WorldConfig world = loadMissionFromString(mf.text, mf.name(), {}, kTickSeconds, from_header).world;
  for (const BoxConfig& b : world.boxes) {
    m.box_size_m.push_back(b.size_m);
    m.box_name.push_back(b.name);
  }
  if (!world.door.enabled) return m;
  m.door_parts = [door = world.door](double door_rad, double handle_rad) {
    // Display colours only.
    const std::array<double, 4> panel_rgba{0.6, 0.45, 0.3, 1.0}, frame_rgba{0.4, 0.4, 0.42, 1.0},
        handle_rgba{0.8, 0.8, 0.2, 1.0};
    std::vector<replay::McapCube> parts;
    const auto add = [&](const std::string& id, const sim::PlacedBox& b, const std::array<double, 4>& rgba) {
      parts.push_back({id, b.centre_m, Quat(b.rotation).normalized(), b.size_m, rgba});
    };
    add("door.panel", sim::doorPanel(door, door_rad), panel_rgba);
    add("door.handle", sim::doorHandle(door, door_rad, handle_rad), handle_rgba);
    const auto frame = sim::doorFrame(door);
    const char* const names[] = {"door.frame_hinge_post", "door.frame_free_post", "door.frame_lintel"};
    for (std::size_t i = 0; i < frame.size(); ++i) add(names[i], frame[i], frame_rgba);
    return parts;
  };
  return m;
}

/// --mcap: the run as MCAP (replay/mcap_export.hpp).
int exportMcapFile(replay::ReplaySession& session, const std::string& file, const std::string& log_path,
                   std::uint64_t every) {
  const replay::McapSceneModel scene = mcapScene(session.header());
  AtomicFile out(file, {log_path}, "--mcap ");
  replay::McapStats st;
  try {
    st = replay::exportMcap(session, out.stream(), every, scene);
  } catch (const Error&) {
    if (!out.error().empty()) throw RunFailure(out.error());
    throw;
  }
  out.commit();
  std::cout << "export: " << st.cycles << " cycles, " << st.records << " input, output and truth messages (every " << every
            << " cycles), " << st.transforms << " transforms, " << st.scenes << " scene updates, " << st.frames << " CAN frames, " << st.events
            << " events -> " << file << "\n";
  // What the file holds, a line per channel (the MCAP test compares these with what a reader finds).
  for (const auto& c : st.channels)
    std::cout << "export: channel " << c.topic << " schema " << c.schema << " messages " << c.messages << "\n";
  if (st.divergent_cycles) {
    std::cerr << "locoman export: warning: " << st.divergent_cycles
              << " replayed outputs differ from the log (run replay --verify)\n";
    return 1;
  }
  return 0;
}

}  // namespace

int exportCommand(int argc, char** argv) {
  Args args("export LOG",
            "Export a run log: --csv FILE (one row per cycle, a column per input and output field) or\n"
            "--candump FILE (frames received and sent, time-stamped by tick). Replays the controller for the\n"
            "outputs the log holds only as hashes. A damaged log (cut, a bad block, appended bytes) is refused\n"
            "with exit 1 and nothing written, unless --allow-damaged. --trace PATH,... --csv FILE writes only\n"
            "those paths (any input, output or state field, as the replay debugger names them: base.pitch,\n"
            "state.pipeline.published.force_on_robot_n[0].xyz[2]) at every cycle of --from..--to.",
            {{"csv", "FILE", "write CSV here", "", OptionKind::kText},
             {"candump", "FILE", "write a candump log here", "", OptionKind::kText},
             {"mcap", "FILE", "write MCAP here (Foxglove, PlotJuggler: docs/replay.md)", "", OptionKind::kText},
             {"every", "N", "with --mcap: the input and output every N cycles (1: all)", "10"},
             {"interface", "NAME", "interface name in the candump log", "can0"},
             {"trace", "PATHS", "with --csv: only these ','-separated paths, state.* too (a column each)", "",
              OptionKind::kText},
             {"from", "CYCLE", "with --trace: the first cycle (N or seconds: 6.359s; default the log's first)", ""},
             {"to", "CYCLE", "with --trace: the last cycle (default the log's last)", ""},
             {"allow-damaged", "", "export a damaged log's readable cycles (else a damaged log is refused)", ""}});
  if (argc < 1 || std::string(argv[0]).rfind("--", 0) == 0) {
    if (argc >= 1 && (std::string(argv[0]) == "--help" || std::string(argv[0]) == "-h")) {
      std::cout << args.help();
      return 0;
    }
    throw Error("usage: locoman export LOG --csv FILE | --candump FILE | --mcap FILE");
  }
  const std::string path = argv[0];
  if (!args.parse(argc - 1, argv + 1)) return 0;
  const bool csv = !args.get("csv").empty(), candump = !args.get("candump").empty(), mcap = !args.get("mcap").empty();
  if (int(csv) + int(candump) + int(mcap) != 1) throw Error("give exactly one of --csv FILE, --candump FILE and --mcap FILE");
  std::uint64_t every = 10;
  {
    const std::string e = args.get("every");
    if (e.empty() || e.find_first_not_of("0123456789") != std::string::npos || e.size() > 9 || std::stoul(e) == 0)
      throw Error("--every '" + e + "': a whole number of cycles, at least 1");
    every = std::stoul(e);
  }
  // Every argument is checked, and the log read, before the output file is created.
  if (candump) validateCandumpInterfaceName(args.get("interface"));
  const replay::RunLogReader log(path);
  printDamage("locoman export: ", log);
  // A damaged log is refused before anything is written (exit 1), unless --allow-damaged: then its
  // readable cycles are exported and the result says it holds only those.
  const bool allow_damaged = args.flag("allow-damaged");
  if (log.damaged() && (!allow_damaged || log.empty())) {
    std::cerr << "locoman export: nothing exported: the log is damaged ("
              << (log.empty() ? std::string("no cycle is readable")
                              : "readable: cycles " + std::to_string(log.firstCycle()) + ".." + std::to_string(log.lastCycle()))
              << (log.empty() ? ")\n" : "; --allow-damaged exports them)\n");
    return kExitRunFailed;
  }
  if (log.empty()) {
    std::cerr << "locoman export: nothing exported: the log holds no cycle\n";
    return kExitRunFailed;
  }
  replay::ReplaySession session(log, controllerRegistry());
  const std::string file = csv ? args.get("csv") : mcap ? args.get("mcap") : args.get("candump");
  if (!args.get("trace").empty()) return exportTrace(session, args, file, path);
  if (!args.get("from").empty() || !args.get("to").empty()) throw Error("--from and --to go with --trace");
  // FILE.partial renamed onto FILE at the end (runtime/output_dir.hpp); never the log itself.
  if (mcap) return exportMcapFile(session, file, path, every);
  AtomicFile out(file, {path}, csv ? "--csv " : "--candump ");
  replay::ExportStats st;
  try {
    st = csv ? replay::exportCsv(session, out.stream()) : replay::exportCandump(session, out.stream(), args.get("interface"));
  } catch (const Error&) {
    if (!out.error().empty()) throw RunFailure(out.error());  // the write failed first (a full disk)
    throw;
  }
  out.commit();
  std::cout << "export: " << st.cycles << " cycles";
  if (candump) std::cout << ", " << st.frames << " frames";
  std::cout << " -> " << file << "\n";
  if (log.damaged())
    std::cout << "export: the log is damaged at byte " << log.completeness().firstBadByte() << ": "
              << (log.completeness().allCyclesRead() ? "every cycle was exported (accepted by --allow-damaged)"
                                                     : "ONLY cycles " + std::to_string(log.firstCycle()) + ".." +
                                                           std::to_string(log.lastCycle()) +
                                                           " were exported (accepted by --allow-damaged)")
              << "\n";
  if (st.divergent_cycles) {
    std::cerr << "locoman export: warning: " << st.divergent_cycles
              << " replayed outputs differ from the log (run replay --verify)\n";
    return 1;
  }
  return 0;
}

}  // namespace locoman::cli
