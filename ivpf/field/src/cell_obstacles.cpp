// The cell's fixed shapes as the field's obstacles (see cell_obstacles.hpp).
#include "ivpf/cell_obstacles.hpp"

#include <algorithm>

namespace ivpf {

// NOLINTNEXTLINE(bugprone-exception-escape): fixed-size variant and Eigen copies only.
int append_cell_shapes(const world::Cell& cell, StepInput& in) noexcept {
  const int shapes = std::clamp(cell.num_shapes, 0, world::kMaxCellShapes);
  int added = 0;
  for (int k = 0; k < shapes && in.num_obstacles < kMaxObstacles; ++k) {
    Obstacle& o = in.obstacles[static_cast<std::size_t>(in.num_obstacles++)];
    o.shape = cell.shapes[static_cast<std::size_t>(k)].shape;
    o.velocity = Vec3::Zero();
    o.id = kCellObstacleId + k;
    ++added;
  }
  return added;
}

}  // namespace ivpf
