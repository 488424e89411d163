// An EDS as a CiA 402 device's object dictionary (see can/config/eds.hpp).
#include <utility>

#include "can/config/eds.hpp"

namespace can::config {

hal::Result<> device_dictionary(const EdsDictionary& eds, std::uint8_t node, std::vector<device::OdEntry>& out) {
  std::vector<device::OdEntry> od;
  od.reserve(eds.entries.size());
  for (const EdsEntry& e : eds.entries) {
    device::OdEntry o;
    o.index = e.index;
    o.subindex = e.subindex;
    o.data_type = e.data_type;
    o.access = e.access;
    o.pdo_mapping = e.pdo_mapping;
    if (co::type_size(e.data_type) == 0) {
      o.default_text = e.default_value;  // VISIBLE_STRING and the like
    } else if (const hal::Result<std::uint32_t> v = default_number(eds, e, node); v) {
      o.default_value = v.value();
    } else {
      return v.error();
    }
    o.value = o.default_value;
    o.text = o.default_text;
    od.push_back(std::move(o));
  }
  out = std::move(od);
  return {};
}

}  // namespace can::config
