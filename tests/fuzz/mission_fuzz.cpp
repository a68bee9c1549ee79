// The mission file loader (config/missions/*.yaml): YAML, the phase list, the
// world section, defaults; every problem is a MissionError (a locoman::Error).
#include "fuzz_support.hpp"
#include "locoman/core/tick.hpp"
#include "locoman/mission/mission.hpp"

LOCOMAN_FUZZ_TEXT(text) { locoman::loadMissionFromString(text, "fuzz.yaml", {}, locoman::kTickSeconds); }
