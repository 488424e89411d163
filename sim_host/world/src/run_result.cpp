// The names of a run's planner and layers (see sim/run_result.hpp).
#include "sim/run_result.hpp"

#include <cstddef>

namespace sim {

namespace {
// An enum's names on the command line and in the result files: the first entry of a value is the
// one printed, the others are accepted too.
template <typename E>
struct Name {
  E value;
  const char* name;
};
constexpr Name<Planner> kPlannerNames[] = {{Planner::kIvpf, "ivpf"},
                                           {Planner::kVpf, "vpf"},
                                           {Planner::kRrt, "rrt"},
                                           {Planner::kRrt, "rrtstar"},
                                           {Planner::kRrt, "informed_rrt"}};
constexpr Name<Layers> kLayerNames[] = {{Layers::kField, "field"}, {Layers::kFirmware, "firmware"}, {Layers::kFull, "full"}};

template <typename E, std::size_t N>
const char* name_of(const Name<E> (&names)[N], E value) noexcept {
  for (const Name<E>& n : names) {
    if (n.value == value) return n.name;
  }
  return "?";
}

template <typename E, std::size_t N>
bool value_of(const Name<E> (&names)[N], const std::string& s, E& out) noexcept {
  for (const Name<E>& n : names) {
    if (s == n.name) {
      out = n.value;
      return true;
    }
  }
  return false;
}
}  // namespace

const char* to_string(Planner p) noexcept { return name_of(kPlannerNames, p); }
bool parse_planner(const std::string& s, Planner& out) noexcept { return value_of(kPlannerNames, s, out); }
const char* to_string(Layers l) noexcept { return name_of(kLayerNames, l); }
bool parse_layers(const std::string& s, Layers& out) noexcept { return value_of(kLayerNames, s, out); }

}  // namespace sim
