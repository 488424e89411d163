#pragma once
// The one YAML reader (and writer) of the controller's parameter sections: the firmware's
// configuration (ivpf:, safety:, route:) and the scenario files (planner.overrides,
// planner.vpf_overrides, safety:, route:) both read them here, so a section means the same
// ivpf::Parameters in either file. The names and the spellings of the choices are ivpf's one
// table (ivpf/parameters.hpp); this file adds only what YAML needs. Start-up code, never on the
// cycle path; yaml-cpp stays out of ivpf/.
#include <string>

#include "hal/base/result.hpp"
#include "ivpf/parameters.hpp"
#include "ivpf/route/route.hpp"
#include "ivpf/safety/safety_filter.hpp"

namespace YAML {
class Node;
}  // namespace YAML

namespace firmware::config {

// Applies a mapping of controller parameters to `p`. Keys: every numeric field of
// ivpf::parameter_names() (max_joint_speed in rad/s, or max_joint_speed_deg in degrees/s, not
// both), the flags tangential and vpf (true | false), and the choices of
// ivpf::choice_parameter_names() by their one spelling (orientation: none | point_at_target |
// full; angular_law: euler_xyz | rotation_vector; theta_rob_tar_origin: arm_point |
// obstacle_point). A retired spelling is refused naming the one to write. `section` ("ivpf",
// "planner.overrides") prefixes the field of an error; errors carry `file` and the line. The key
// `skip` (when not nullptr) is left to the caller. The values are not validated here
// (ivpf::validate).
hal::Result<> read_parameters(const YAML::Node& map, const std::string& file, const std::string& section,
                              ivpf::Parameters& p, const char* skip = nullptr);

// A mapping of safety-layer (safety:) or route (route:) parameters through that section's one
// table (ivpf::safety::set_safety_parameter, ivpf::route::set_route_parameter): `enabled` is true | false, every
// other key a number. Not validated here either.
hal::Result<> read_safety_parameters(const YAML::Node& map, const std::string& file, const std::string& section,
                                     ivpf::safety::SafetyParameters& p);
hal::Result<> read_route_parameters(const YAML::Node& map, const std::string& file, const std::string& section,
                                    ivpf::route::RouteParameters& p);

// The spelling that replaced the retired `value` of the choice `name` (orientation: point ->
// point_at_target; angular_law: euler -> euler_xyz, rotvec -> rotation_vector); nullptr when
// `value` was never a spelling of `name`.
const char* replacement_spelling(const char* name, const char* value) noexcept;

// Every ivpf::Parameters field by its name: the numbers of ivpf::parameter_names(), the flags
// tangential and vpf (0 / 1), the choices of ivpf::choice_parameter_names() by the index of their
// spelling (orientation: 0 none, 1 point_at_target, 2 full; angular_law: 0 euler_xyz,
// 1 rotation_vector; theta_rob_tar_origin: 0 arm_point, 1 obstacle_point). False for an unknown
// name or a value out of range.
bool set_ivpf_parameter(ivpf::Parameters& p, const std::string& name, double value) noexcept;

// Every field as "name: value" lines (YAML, exact numbers, the choices' spellings), which
// read_parameters() reads back to the same set.
std::string ivpf_parameters_yaml(const ivpf::Parameters& p, const std::string& indent);

}  // namespace firmware::config
