#include "locoman/runtime/mission_belief.hpp"

#include <algorithm>

namespace locoman {

ObservationTrackerConfig missionObservationConfig(const Mission& mission, const RobotModel& model) {
  ObservationTrackerConfig c;
  c.num_objects = std::min<int>(static_cast<int>(mission.belief.boxes.size()), kMaxObservedObjects);
  for (int i = 0; i < c.num_objects; ++i)
    c.objects[static_cast<std::size_t>(i)].grasp_point_m = mission.belief.boxes[static_cast<std::size_t>(i)].grasp_point_m;
  c.door = mission.belief.door.enabled;
  c.grasp_distance_m = model.config().gripper.grasp_distance_m;
  return c;
}

}  // namespace locoman
