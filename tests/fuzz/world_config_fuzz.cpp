// The simulated world's loader (config/world/*.yaml).
#include "fuzz_support.hpp"
#include "sim/world_config.hpp"

LOCOMAN_FUZZ_TEXT(text) { locoman::sim::loadWorldConfigFromString(text, "fuzz.yaml"); }
