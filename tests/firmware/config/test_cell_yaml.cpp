// The `cell:` section (firmware/config/cell_yaml.hpp), shared by the firmware's configuration and
// the scenario files: every key read into ivpf::world::Cell, the writer's text read back to the
// same cell, and every refusal naming the file, the line and the field.
#include <cmath>
#include <string>
#include <variant>

#include "firmware/config/cell_yaml.hpp"
#include "firmware/config/config_file.hpp"
#include "firmware/cycle/config.hpp"
#include "result_text.hpp"

#include <CppUTest/TestHarness.h>

namespace {

namespace world = ivpf::world;
namespace geo = ivpf::geometry;

constexpr const char* kCell =
    "cell:\n"
    "  plane_z: -0.02\n"
    "  shapes:\n"
    "    - {name: wall, type: box, position: [0.5, 0, 0.4], size: [0.04, 0.8, 0.8], rpy_deg: [0, 0, 30]}\n"
    "    - {name: post, type: capsule, position: [-0.3, 0.3, 0.4], radius: 0.05, half_length: 0.4,\n"
    "       orientation: [0.7071067811865476, 0.7071067811865476, 0, 0]}\n"
    "    - {name: lamp, type: sphere, position: [0, 0.5, 0.9], radius: 0.1}\n"
    "  zones:\n"
    "    - {name: operator, position: [0, -0.6, 0.5], size: [0.6, 0.2, 1.0]}\n"
    "    - {name: fixture top, position: [0.3, 0.3, 0.1], size: [0.2, 0.2, 0.2], applies_to: tool}\n";

std::string parse_error(const std::string& yaml) {
  firmware::cycle::Config c;
  std::string err;
  if (passed(firmware::config::parse_config(yaml, "c.yaml", c), err)) return "accepted";
  return err;
}

struct Refusal {
  std::string yaml;
  const char* expected;
};

std::string nine_shapes() {
  std::string l = "cell:\n  shapes:\n";
  for (int i = 0; i < 9; ++i) {
    l += "    - {name: s" + std::to_string(i) + ", type: sphere, position: [0, 0, 1], radius: 0.1}\n";
  }
  return l;
}

const Refusal kRefusals[] = {
    {"cell: {shapes: [{name: a, type: cone, position: [0, 0, 0]}]}\n",
     "c.yaml:1: cell.shapes[0].type: expected sphere, capsule or box, got 'cone'"},
    {"cell: {shapes: [{type: sphere, position: [0, 0, 0], radius: 0.1}]}\n", "cell.shapes[0].name: missing"},
    {"cell:\n  shapes: [{name: a, type: sphere, position: [0, 0, 0.5], radius: 0.1}]\n"
     "  zones: [{name: a, position: [0, 0, 0.5], size: [1, 1, 1]}]\n",
     "cell.zones[0].name: 'a' given twice"},
    {"cell: {zones: [{name: z, position: [0, 0, 0], size: [0.1, 0, 0.1]}]}\n",
     "cell.zones[0].size: every edge length must be in (0, 10] m"},
    {"cell: {zones: [{name: z, position: [0, 0, 0], size: [1, 1, 1], applies_to: hand}]}\n",
     "cell.zones[0].applies_to: expected arm (every moving body) or tool"},
    {"cell: {shapes: [{name: a, type: sphere, position: [0, 0, 0], radius: -1}]}\n", "cell.shapes[0].radius:"},
    {"cell: {shapes: [{name: a, type: sphere, position: [0, 0], radius: 0.1}]}\n",
     "cell.shapes[0].position: expected a list of 3 numbers"},
    {"cell: {shapes: [{name: 'a\"b', type: sphere, position: [0, 0, 0], radius: 0.1}]}\n",
     "cell.shapes[0].name: letters, digits"},
    {"cell: {shapes: [{name: a, type: box, position: [0, 0, 0], size: [1, 1, 1], orientation: [1, 1, 0, 0]}]}\n",
     "cell.shapes[0].orientation: expected a unit quaternion"},
    {nine_shapes(), "cell.shapes: at most 8 entries, got 9"},
    {"cell: {walls: []}\n", "cell.walls: unknown key"},
    {"cell: {plane_z: 0.1}\n", "cell.plane_z: must be in [-1, 0] m"},
};

// yaml-cpp allocates some statics lazily (first parse, first error paths, the emitter's quoting);
// run every input once before CppUTest's per-test leak detector starts counting.
const bool g_warm = [] {
  (void)parse_error(kCell);
  for (const Refusal& r : kRefusals) (void)parse_error(r.yaml);
  firmware::cycle::Config c;
  std::string err;
  (void)passed(firmware::config::parse_config(kCell, "c.yaml", c), err);
  (void)parse_error("cell:\n" + firmware::config::cell_yaml(c.cell, "  "));
  return true;
}();

}  // namespace

TEST_GROUP(CellYaml){};

TEST(CellYaml, EveryKeyIsRead) {
  firmware::cycle::Config c;
  std::string err;
  CHECK_TRUE_TEXT(passed(firmware::config::parse_config(kCell, "c.yaml", c), err), err.c_str());
  const world::Cell& cell = c.cell;
  CHECK_TRUE(cell.mounting_plane);
  DOUBLES_EQUAL(-0.02, cell.plane_z, 0.0);
  LONGS_EQUAL(3, cell.num_shapes);
  LONGS_EQUAL(2, cell.num_zones);
  STRCMP_EQUAL("wall", cell.shapes[0].name.data());
  const auto& wall = std::get<geo::Box>(cell.shapes[0].shape);
  DOUBLES_EQUAL(0.02, wall.half_extents.x(), 1e-15);
  DOUBLES_EQUAL(0.4, wall.half_extents.y(), 1e-15);
  DOUBLES_EQUAL(std::cos(M_PI / 6), wall.rotation(0, 0), 1e-12);  // 30 degrees about z
  DOUBLES_EQUAL(std::sin(M_PI / 6), wall.rotation(1, 0), 1e-12);
  // The post: 90 degrees about x turns its axis (z) to -y.
  const auto& post = std::get<geo::Capsule>(cell.shapes[1].shape);
  DOUBLES_EQUAL(-0.3, post.a.x(), 1e-12);
  DOUBLES_EQUAL(0.3 + 0.4, post.a.y(), 1e-12);
  DOUBLES_EQUAL(0.3 - 0.4, post.b.y(), 1e-12);
  DOUBLES_EQUAL(0.05, post.radius, 0.0);
  DOUBLES_EQUAL(0.1, std::get<geo::Sphere>(cell.shapes[2].shape).radius, 0.0);
  STRCMP_EQUAL("operator", cell.zones[0].name.data());
  CHECK_FALSE(cell.zones[0].tool_only);
  DOUBLES_EQUAL(0.5, cell.zones[0].box.half_extents.z(), 1e-15);
  STRCMP_EQUAL("fixture top", cell.zones[1].name.data());
  CHECK_TRUE(cell.zones[1].tool_only);
}

TEST(CellYaml, WrittenTextReadsBackToTheSameCell) {
  firmware::cycle::Config c;
  std::string err;
  CHECK_TRUE_TEXT(passed(firmware::config::parse_config(kCell, "c.yaml", c), err), err.c_str());
  const std::string text = "cell:\n" + firmware::config::cell_yaml(c.cell, "  ");
  firmware::cycle::Config back;
  CHECK_TRUE_TEXT(passed(firmware::config::parse_config(text, "back.yaml", back), err), (err + "\n" + text).c_str());
  LONGS_EQUAL(c.cell.num_shapes, back.cell.num_shapes);
  LONGS_EQUAL(c.cell.num_zones, back.cell.num_zones);
  DOUBLES_EQUAL(c.cell.plane_z, back.cell.plane_z, 0.0);
  // Every element at the same distance from a set of probe points (the shapes' own geometry, not
  // their spelling, is what must survive).
  for (int e = 0; e < world::cell_elements(c.cell); ++e) {
    const int element = world::cell_element(c.cell, e);
    STRCMP_EQUAL(world::cell_element_name(c.cell, element), world::cell_element_name(back.cell, element));
    for (int k = 0; k < 20; ++k) {
      const geo::Shape probe = geo::Sphere{ivpf::Vec3(0.1 * (k % 5) - 0.2, 0.07 * k - 0.6, 0.05 * k), 0.01};
      DOUBLES_EQUAL(world::cell_distance(c.cell, element, probe).distance,
                    world::cell_distance(back.cell, element, probe).distance, 1e-12);
    }
  }
  CHECK_EQUAL(c.cell.zones[1].tool_only, back.cell.zones[1].tool_only);
}

TEST(CellYaml, RefusalsNameFileLineAndField) {
  for (const Refusal& r : kRefusals) STRCMP_CONTAINS(r.expected, parse_error(r.yaml).c_str());
}
