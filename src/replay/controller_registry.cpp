#include "locoman/replay/controller_registry.hpp"

#include <sstream>

#include "locoman/estimation/estimation_config.hpp"

#include "locoman/arm/arm_driver.hpp"
#include "locoman/config/robot_config.hpp"
#include "locoman/core/error.hpp"
#include "locoman/locomotion/locomotion_config.hpp"
#include "locoman/mission/mission.hpp"
#include "locoman/model/robot_model.hpp"
#include "locoman/mpc/convex_mpc.hpp"
#include "locoman/planner/object_planner.hpp"
#include "locoman/pose/pose_config.hpp"
#include "locoman/manipulation/mission_controller.hpp"
#include "locoman/runtime/stand_controller.hpp"
#include "locoman/runtime/walk_controller.hpp"

namespace locoman::replay {

std::string ControllerKind::phaseName(int phase) const {
  if (phase >= 0 && static_cast<std::size_t>(phase) < phase_names.size()) return phase_names[phase];
  return std::to_string(phase);
}

int ControllerKind::phaseNumber(const std::string& n) const {
  for (std::size_t i = 0; i < phase_names.size(); ++i)
    if (phase_names[i] == n) return static_cast<int>(i);
  return -1;
}

void ControllerRegistry::add(ControllerKind kind) {
  for (auto& k : kinds_)
    if (k.name == kind.name) {
      k = std::move(kind);
      return;
    }
  kinds_.push_back(std::move(kind));
}

const ControllerKind& ControllerRegistry::get(const std::string& name) const {
  for (const auto& k : kinds_)
    if (k.name == name) return k;
  std::string known;
  for (const auto& k : kinds_) known += (known.empty() ? "" : ", ") + k.name;
  throw Error("unknown controller kind '" + name + "' (this build replays: " + known + ")");
}

std::vector<std::string> ControllerRegistry::names() const {
  std::vector<std::string> v;
  for (const auto& k : kinds_) v.push_back(k.name);
  return v;
}

namespace {

/// The state estimator's configuration and start the run used (header file
/// "estimation", param "estimation_start_m" = "x y"); a log without them: the defaults.
template <typename C>
void configureEstimatorFrom(const LogHeader& h, C& controller) {
  if (!h.hasFile("estimation")) return;
  const LogConfigFile& f = h.file("estimation");
  Vec3 start = Vec3::Zero();
  std::istringstream s(h.param("estimation_start_m", "0 0"));
  s >> start.x() >> start.y();
  if (!s) throw Error("the log header's estimation_start_m '" + h.param("estimation_start_m") + "' is not 'x y'");
  controller.configureEstimator(loadEstimationConfigFromString(f.text, f.name()), start);
}

std::shared_ptr<RobotModel> robotFrom(const LogHeader& h) {
  const LogConfigFile& f = h.file("robot");
  return std::make_shared<RobotModel>(loadRobotConfigFromString(f.text, f.name()));
}

ArmDriverConfig driverFrom(const LogHeader& h) {
  const LogConfigFile& f = h.file("arm_driver");
  return loadArmDriverConfigFromString(f.text, f.name());
}

BuiltController buildStand(const LogHeader& h) {
  BuiltController b;
  auto model = robotFrom(h);
  const LogConfigFile& s = h.file("stand");
  auto c = std::make_unique<StandController>(*model, loadStandConfigFromString(s.text, s.name()), driverFrom(h));
  configureEstimatorFrom(h, *c);
  b.snapshotable = c.get();
  b.controller = std::move(c);
  b.owned = model;
  return b;
}

BuiltController buildWalk(const LogHeader& h) {
  BuiltController b;
  auto model = robotFrom(h);
  const LogConfigFile& l = h.file("locomotion");
  LocomotionConfig loco = loadLocomotionConfigFromString(l.text, l.name());
  const std::string gait = h.param("gait");
  if (!gait.empty()) loco.walking_gait = gaitFromName(gait);
  const LogConfigFile& m = h.file("mpc");
  const MpcConfig mpc = loadMpcConfigFromString(m.text, m.name());
  const ArmDriverConfig driver = driverFrom(h);
  auto c = std::make_unique<WalkController>(*model, loco, mpc, &driver);
  configureEstimatorFrom(h, *c);
  b.snapshotable = c.get();
  b.controller = std::move(c);
  b.owned = model;
  return b;
}

/// What a mission controller refers to, kept alive with it.
struct MissionParts {
  std::shared_ptr<RobotModel> model;
  Mission mission;
};

BuiltController buildMission(const LogHeader& h) {
  auto parts = std::make_shared<MissionParts>();
  parts->model = robotFrom(h);
  const LogConfigFile& l = h.file("locomotion");
  const LocomotionConfig loco = loadLocomotionConfigFromString(l.text, l.name());
  const LogConfigFile& m = h.file("mpc");
  const MpcConfig mpc = loadMpcConfigFromString(m.text, m.name());
  const ArmDriverConfig driver = driverFrom(h);
  const LogConfigFile& pl = h.file("planner");
  const PlannerConfig planner = loadPlannerConfigFromString(pl.text, pl.name());
  const LogConfigFile& po = h.file("pose");
  const PoseConfig pose = loadPoseConfigFromString(po.text, po.name());
  const LogConfigFile& mc = h.file("mission_controller");
  const MissionControllerConfig mc_cfg = loadMissionControllerConfigFromString(mc.text, mc.name());
  // The files the mission names come from the header, never from the disk.
  // Named as stored in the log ("the world config stored in LOG (from PATH)"), never as the file on disk.
  const MissionFileReader from_header = [&h](const std::string& path) -> MissionFileText {
    for (const LogConfigFile& f : h.files)
      if ((f.role == "world" || f.role == "phase_defaults") && f.path == path) return MissionFileText(f.text, f.name());
    throw Error("the log header holds no world or phase_defaults text for '" + path + "'");
  };
  const LogConfigFile& mf = h.file("mission");
  MissionChecks checks;  // as `run` checked it (run_command.cpp)
  checks.loco = &loco;
  checks.loco_source = l.name();
  const RobotModel::HeightRange reach = parts->model->standHeightRange(0.0);
  checks.has_stand_reach = true;
  checks.stand_min_height_m = reach.min_m;
  checks.stand_max_height_m = reach.max_m;
  checks.robot_source = h.file("robot").name();
  parts->mission = loadMissionFromString(mf.text, mf.name(), {}, checks, from_header);
  const MissionVariant variant = missionVariantFromName(h.param("controller"));
  auto c = std::make_unique<MissionController>(*parts->model, parts->mission, loco, mpc, &driver, planner, pose,
                                               mc_cfg, variant);
  configureEstimatorFrom(h, *c);
  BuiltController b;
  b.phase_names = c->phaseNames();
  b.snapshotable = c.get();
  b.controller = std::move(c);
  b.owned = parts;
  return b;
}

}  // namespace

void addRuntimeControllers(ControllerRegistry& r) {
  r.add(ControllerKind{"stand", buildStand, {"crouch", "standing_up", "holding"}});
  r.add(ControllerKind{"walk", buildWalk, {"stand_up", "balance", "walking", "hold_no_estimate"}});
  // Phase names per log: the mission's phases, then done, safe_stop (BuiltController::phase_names).
  r.add(ControllerKind{"mission", buildMission, {}});
}

}  // namespace locoman::replay
