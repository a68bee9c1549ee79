#include "locoman/replay/controller_setup.hpp"

#include <cstdio>
#include <sstream>

#include "locoman/core/error.hpp"
#include "locoman/runtime/walk_controller.hpp"

namespace locoman::replay {
namespace {

/// The setup's own overrides: those of the run's config files; the others are the mission's (its tree
/// and the files it names: robot, locomotion, mpc, ...) and the simulator's (sensors.*).
const std::vector<std::string> kRunConfigKeys = {"pose", "planner", "mission_controller", "sensors", "estimation"};

/// The estimator's config and start a header records (a log without them: none, the controller's defaults).
void estimationFrom(const LogHeader& h, ControllerSetup& s) {
  if (!h.hasFile("estimation")) return;
  const LogConfigFile& f = h.file("estimation");
  std::istringstream in(h.param("estimation_start_m", "0 0"));
  in >> s.estimation_start_m.x() >> s.estimation_start_m.y();
  if (!in) throw Error("the log header's estimation_start_m '" + h.param("estimation_start_m") + "' is not 'x y'");
  s.estimation = loadEstimationConfigFromString(f.text, f.name());
}

template <typename C>
void configureEstimator(const ControllerSetup& s, C& controller) {
  if (s.estimation) controller.configureEstimator(*s.estimation, s.estimation_start_m);
}

/// The checks of a mission against the configuration it runs with (mission.hpp), the same for a run and a replay.
MissionChecks missionChecks(const LocomotionConfig& loco, const std::string& loco_source, const RobotModel& model,
                            const std::string& robot_source) {
  MissionChecks checks;
  checks.loco = &loco;
  checks.loco_source = loco_source;
  const RobotModel::HeightRange reach = model.standHeightRange(0.0);
  checks.has_stand_reach = true;
  checks.stand_min_height_m = reach.min_m;
  checks.stand_max_height_m = reach.max_m;
  checks.robot_source = robot_source;
  return checks;
}

/// What a built controller refers to, kept alive with it.
struct Owned {
  ControllerSetup setup;
  std::unique_ptr<RobotModel> model;
};

}  // namespace

void ControllerSetup::writeTo(LogHeader& h) const {
  h.controller = kind;
  for (const auto& [k, v] : recorded.params) h.setParam(k, v);
  for (const LogConfigFile& f : recorded.files) h.addText(f.role, f.path, f.text);
}

void recordEstimation(LogHeader& header, const std::string& path, const std::vector<ConfigOverride>& overrides,
                      double start_x_m, double start_y_m) {
  header.addFile("estimation", path, overrides);
  char b[64];
  std::snprintf(b, sizeof b, "%.17g %.17g", start_x_m, start_y_m);  // exact round trip
  header.setParam("estimation_start_m", b);
}

void recordEstimation(ControllerSetup& s, const std::string& path, const std::vector<ConfigOverride>& overrides,
                      double start_x_m, double start_y_m) {
  recordEstimation(s.recorded, path, overrides, start_x_m, start_y_m);
  // Read back from the recorded text, as a replay does.
  estimationFrom(s.recorded, s);
}

ControllerSetup setupFromHeader(const LogHeader& h) {
  ControllerSetup s;
  s.kind = h.controller;
  s.recorded.controller = h.controller;
  s.recorded.params = h.params;
  s.recorded.files = h.files;
  const LogConfigFile& r = h.file("robot");
  s.robot = loadRobotConfigFromString(r.text, r.name());
  const LogConfigFile& a = h.file("arm_driver");
  s.arm_driver = loadArmDriverConfigFromString(a.text, a.name());
  estimationFrom(h, s);
  if (s.kind == "stand") {
    const LogConfigFile& st = h.file("stand");
    s.stand = loadStandConfigFromString(st.text, st.name());
    return s;
  }
  if (s.kind != "walk" && s.kind != "mission") throw Error("no controller setup for the kind '" + s.kind + "'");
  const LogConfigFile& l = h.file("locomotion");
  s.locomotion = loadLocomotionConfigFromString(l.text, l.name());
  const LogConfigFile& m = h.file("mpc");
  s.mpc = loadMpcConfigFromString(m.text, m.name());
  if (s.kind == "walk") {
    const std::string gait = h.param("gait");
    if (!gait.empty()) s.locomotion.walking_gait = gaitFromName(gait);
    return s;
  }
  const LogConfigFile& pl = h.file("planner");
  s.planner = loadPlannerConfigFromString(pl.text, pl.name());
  const LogConfigFile& po = h.file("pose");
  s.pose = loadPoseConfigFromString(po.text, po.name());
  const LogConfigFile& mc = h.file("mission_controller");
  s.mission_controller = loadMissionControllerConfigFromString(mc.text, mc.name());
  // The files the mission names come from the header, never from the disk.
  // Named as stored in the log ("the world config stored in LOG (from PATH)"), never as the file on disk.
  const MissionFileReader from_header = [&h](const std::string& path) -> MissionFileText {
    for (const LogConfigFile& f : h.files)
      if ((f.role == "world" || f.role == "phase_defaults") && f.path == path) return MissionFileText(f.text, f.name());
    throw Error("the log header holds no world or phase_defaults text for '" + path + "'");
  };
  const LogConfigFile& mf = h.file("mission");
  const RobotModel model(s.robot);
  const MissionChecks checks = missionChecks(s.locomotion, l.name(), model, r.name());  // as `run` checked it
  s.mission = loadMissionFromString(mf.text, mf.name(), {}, checks, from_header);
  s.variant = missionVariantFromName(h.param("controller"));
  return s;
}

ControllerSetup missionSetupFromFiles(const MissionSetupFiles& f) {
  ControllerSetup s;
  s.kind = "mission";
  s.overrides = f.overrides;
  const std::vector<ConfigOverride>& all = f.overrides;
  const std::vector<ConfigOverride> rest = overridesNotUnder(all, kRunConfigKeys);
  s.planner = loadPlannerConfig(f.planner, overridesUnder(all, "planner"));
  s.pose = loadPoseConfig(f.pose, overridesUnder(all, "pose"));
  s.mission_controller = loadMissionControllerConfig(f.mission_controller, overridesUnder(all, "mission_controller"));
  const MissionConfigFiles files = loadMissionConfigFiles(f.mission, rest, /*files_must_exist=*/true);
  const std::vector<ConfigOverride> loco_o = overridesUnder(rest, "locomotion");
  const std::vector<ConfigOverride> mpc_o = overridesUnder(rest, "mpc");
  const std::vector<ConfigOverride> robot_o = overridesUnder(rest, "robot");
  for (const char* key : {"stand", "arm_driver"})
    if (!overridesUnder(rest, key).empty())
      throw Error(std::string("--set ") + key +
                  ".*: this file is not overridable from `run` (edit a copy and name it in the mission's configs:)");
  s.locomotion = loadLocomotionConfig(files.locomotion, loco_o);
  // The stand file is named by the mission but not read by its run: it must load all the same.
  loadStandConfig(files.stand);
  s.robot = loadRobotConfig(files.robot, robot_o);
  {
    const RobotModel model(s.robot);
    checkStandHeightWithinReach(s.locomotion, model);
    s.mission = loadMission(f.mission, rest, missionChecks(s.locomotion, files.locomotion, model, files.robot));
  }
  if (static_cast<int>(s.mission.world.boxes.size()) > kMaxObservedObjects)
    throw Error(f.mission + ": at most " + std::to_string(kMaxObservedObjects) + " boxes can be observed");
  const bool manipulates = !s.mission.belief.boxes.empty() || s.mission.belief.door.enabled;
  s.variant = f.variant.empty() ? (manipulates ? MissionVariant::kLocoManip : MissionVariant::kBaseline)
                                : missionVariantFromName(f.variant);
  s.mpc = loadMpcConfig(files.mpc, mpc_o);
  s.arm_driver = loadArmDriverConfig(s.mission.configs.arm_driver);
  // The recorded form: every text the controller is built from, after the overrides, so `replay`
  // rebuilds it without the disk.
  LogHeader& h = s.recorded;
  h.controller = s.kind;
  h.setParam("controller", missionVariantName(s.variant));
  for (const MissionSourceText& t : s.mission.sources) h.addText(t.role, t.path, t.text);
  h.addFile("robot", s.mission.configs.robot, robot_o);
  h.addFile("locomotion", files.locomotion, loco_o);
  h.addFile("mpc", files.mpc, mpc_o);
  h.addFile("arm_driver", s.mission.configs.arm_driver);
  h.addFile("planner", f.planner, overridesUnder(all, "planner"));
  h.addFile("pose", f.pose, overridesUnder(all, "pose"));
  h.addFile("mission_controller", f.mission_controller, overridesUnder(all, "mission_controller"));
  // The estimator is told the mission's start (x, y).
  recordEstimation(s, f.estimation, overridesUnder(all, "estimation"), s.mission.world.robot_start.position_m.x(),
                   s.mission.world.robot_start.position_m.y());
  return s;
}

std::unique_ptr<MissionController> makeMissionController(const ControllerSetup& s, const RobotModel& model) {
  if (s.kind != "mission") throw Error("a mission controller from a '" + s.kind + "' setup");
  return std::make_unique<MissionController>(model, s.mission, s.locomotion, s.mpc, &s.arm_driver, s.planner, s.pose,
                                             s.mission_controller, s.variant);
}

BuiltController buildController(const ControllerSetup& setup) {
  auto owned = std::make_shared<Owned>();
  owned->setup = setup;
  const ControllerSetup& s = owned->setup;
  owned->model = std::make_unique<RobotModel>(s.robot);
  const RobotModel& model = *owned->model;
  BuiltController b;
  if (s.kind == "stand") {
    auto c = std::make_unique<StandController>(model, *s.stand, s.arm_driver);
    configureEstimator(s, *c);
    b.snapshotable = c.get();
    b.controller = std::move(c);
  } else if (s.kind == "walk") {
    auto c = std::make_unique<WalkController>(model, s.locomotion, s.mpc, &s.arm_driver);
    configureEstimator(s, *c);
    b.snapshotable = c.get();
    b.controller = std::move(c);
  } else {
    std::unique_ptr<MissionController> c = makeMissionController(s, model);
    configureEstimator(s, *c);
    b.phase_names = c->phaseNames();
    b.snapshotable = c.get();
    b.controller = std::move(c);
  }
  b.owned = owned;
  return b;
}

}  // namespace locoman::replay
