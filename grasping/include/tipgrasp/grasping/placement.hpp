#pragma once
/// Placing an object model on a table: the plane z = 0 of the world W, z up.

#include "tipgrasp/core/types.hpp"
#include "tipgrasp/grasping/object_model.hpp"

namespace tipgrasp::grasping {

/// The object's frame in W when it rests on the table: standing on its longest side's end (the longest
/// bounding-box axis of its model turned onto W's z, a bottle upright), or, for an object that rests flat
/// (ObjectModel::restsFlat), lying on its largest face (the shortest axis up, the side nearer its centre of
/// mass down); turned by `yaw` (rad) about W's z, with its bounding box's centre above (x, y) (m) and its
/// lowest point on z = 0.
Pose restingPoseOnTable(const ObjectModel& object, double x, double y, double yaw);

}  // namespace tipgrasp::grasping
