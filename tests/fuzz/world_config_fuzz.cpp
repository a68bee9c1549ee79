// The world description's loader (config/world/*.yaml, a mission's world:).
#include "fuzz_support.hpp"
#include "locoman/config/world_config.hpp"

LOCOMAN_FUZZ_TEXT(text) { locoman::loadWorldConfigFromString(text, "fuzz.yaml"); }
