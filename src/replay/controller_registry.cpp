#include "locoman/replay/controller_registry.hpp"

#include "locoman/core/error.hpp"
#include "locoman/replay/controller_setup.hpp"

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

// Every kind through the one setup (controller_setup.hpp): the header's texts parsed as the run's
// files were, the controller built by the same function the run command uses.
BuiltController buildFromHeader(const LogHeader& h) { return buildController(setupFromHeader(h)); }

}  // namespace

void addRuntimeControllers(ControllerRegistry& r) {
  r.add(ControllerKind{"stand", buildFromHeader, {"crouch", "standing_up", "holding"}});
  r.add(ControllerKind{"walk", buildFromHeader, {"stand_up", "balance", "walking", "hold_no_estimate"}});
  // Phase names per log: the mission's phases, then done, safe_stop (BuiltController::phase_names).
  r.add(ControllerKind{"mission", buildFromHeader, {}});
}

}  // namespace locoman::replay
