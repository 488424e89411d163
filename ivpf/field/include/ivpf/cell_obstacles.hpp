#pragma once
// The cell's fixed shapes as the field's obstacles: appended to a step's input after the sensor's
// tracks, static (velocity 0), so that the field repels from tables, walls and posts as from any
// obstacle, and the safety layer's obstacle dampers and the separation monitor see them too (the
// self damper keeps them as cell elements as well, docs/safety.md). Keep-out zones and the
// mounting plane are not appended: they are constraints, not things to steer round.
//
// Contract: fixed size, no heap, noexcept.
#include "ivpf/controller.hpp"

namespace ivpf {

// Ids of the appended shapes: kCellObstacleId + k for cell shape k (the sensor's ids are 0-255).
inline constexpr int kCellObstacleId = 1000;

// Appends the cell's shapes to `in` while it has room (kMaxObstacles); returns how many were
// appended. A shape left out for want of room is still kept off by the safety layer's self damper.
int append_cell_shapes(const world::Cell& cell, StepInput& in) noexcept;

}  // namespace ivpf
