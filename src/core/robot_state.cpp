#include "locoman/core/robot_state.hpp"

namespace locoman {

// The names of the observation and gripper enums (core/enum_names.hpp).
namespace {
const char* const kObservationSourceNames[] = {"none", "ground_truth", "estimate", "perception", "kinematics"};
const char* const kGripperCommandNames[] = {"keep", "open", "close"};
}  // namespace

EnumNames enumNames(ObservationSource) { return enumNamesOf<ObservationSource::kKinematics>(kObservationSourceNames); }
EnumNames enumNames(GripperCommand) { return enumNamesOf<GripperCommand::kClose>(kGripperCommandNames); }

}  // namespace locoman
