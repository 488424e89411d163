#pragma once
// The one YAML reader (and writer) of the `cell:` section: the firmware's configuration and the
// scenario files both read it here, so a cell means the same ivpf::world::Cell in either file.
//
//   cell:
//     mounting_plane: true          # the half-space z < plane_z is solid (default true)
//     plane_z: 0.0                  # m, in [-1, 0] (the base's foot is z = 0)
//     shapes:                       # fixed shapes, at most 8 (tables, walls, posts, fixtures)
//       - {name: wall, type: box, position: [x, y, z], size: [lx, ly, lz], rpy_deg: [r, p, y]}
//       - {name: post, type: capsule, position: [...], radius: r, half_length: h, orientation: [w, x, y, z]}
//       - {name: lamp, type: sphere, position: [...], radius: r}
//     zones:                        # keep-out zones, at most 8: boxes the arm must not enter
//       - {name: operator, position: [x, y, z], size: [lx, ly, lz], applies_to: arm | tool}
//
// Sizes and orientations as the scenario's obstacles: a box's `size` is its edge lengths, a
// capsule's axis is its orientation's z axis, `orientation` a unit quaternion [w, x, y, z] or
// `rpy_deg` fixed-axis angles (R = Rz Ry Rx). A zone applies to every moving body (`arm`, the
// default) or only to the hand's (`tool`). Names are unique, 1-31 bytes. Start-up code only.
#include <string>

#include "hal/base/result.hpp"
#include "ivpf/world/self.hpp"

namespace YAML {
class Node;
}  // namespace YAML

namespace firmware::config {

// Reads the mapping `map` (the section `section`, e.g. "cell") into `cell`: keys not given keep
// their value. Errors carry `file`, the line and the field ("cell.zones[1].size: ...").
hal::Result<> read_cell(const YAML::Node& map, const std::string& file, const std::string& section,
                        ivpf::world::Cell& cell);

// The section's body as YAML lines, each prefixed by `indent` (exact numbers), which read_cell()
// reads back to the same cell (to rounding of the orientations: 1e-15).
std::string cell_yaml(const ivpf::world::Cell& cell, const std::string& indent);

}  // namespace firmware::config
