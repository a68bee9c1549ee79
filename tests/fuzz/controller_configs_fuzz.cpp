// The controller configuration loaders (config/controller/*.yaml): each sees
// the same input.
#include "fuzz_support.hpp"
#include "locoman/locomotion/locomotion_config.hpp"
#include "locoman/mpc/convex_mpc.hpp"
#include "locoman/runtime/stand_controller.hpp"

LOCOMAN_FUZZ_TEXT(text) {
  try { locoman::loadLocomotionConfigFromString(text, "fuzz.yaml"); } catch (const locoman::Error&) {}
  try { locoman::loadMpcConfigFromString(text, "fuzz.yaml"); } catch (const locoman::Error&) {}
  locoman::loadStandConfigFromString(text, "fuzz.yaml");
}
