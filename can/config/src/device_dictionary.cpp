// An EDS as a CiA 402 device's object dictionary (see can/config/eds.hpp).
#include <utility>

#include "can/config/eds.hpp"

namespace can::config {

namespace {

// The power-on value of an object the file gives no DefaultValue (CiA 306: a number is then 0),
// where the device's own identity says more: the file's [DeviceInfo] numbers in 0x1018, a CiA 402
// servo drive in 0x1000, and in 0x6502 the modes whose objects the file has.
std::uint64_t without_default(const EdsDictionary& eds, const EdsEntry& e) {
  if (e.index == 0x1018 && e.subindex == 1 && eds.has_vendor) return eds.vendor;
  if (e.index == 0x1018 && e.subindex == 2 && eds.has_product) return eds.product;
  if (e.index == 0x1000 && e.subindex == 0) return 0x00020192U;  // CiA 402, servo drive
  if (e.index == 0x6502 && e.subindex == 0) {
    const auto mappable32 = [&](std::uint16_t i, std::uint8_t s) {
      const EdsEntry* o = eds.find(i, s);
      return o != nullptr && o->pdo_mapping && co::type_size(o->data_type) == 4;
    };
    std::uint64_t modes = 0;
    if (mappable32(0x60FF, 0)) modes |= (1U << 2) | (1U << 8);  // pv, csv
    if (mappable32(0x607A, 0)) modes |= (1U << 0) | (1U << 7);  // pp, csp
    if (mappable32(0x60C1, 1)) modes |= 1U << 6;                 // ip
    return modes;
  }
  return 0;
}

}  // namespace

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
    const int size = co::type_size(e.data_type);
    if (size == 0) {
      o.default_text = e.default_value;  // VISIBLE_STRING and the like
    } else {
      std::uint64_t v = 0;
      if (!e.has_default) {
        v = without_default(eds, e);
      } else if (const hal::Result<std::uint64_t> r = default_value(eds, e, node); r) {
        v = r.value();
      } else {
        return r.error();
      }
      if (size > 4) {
        // 64-bit objects travel as their 8 little-endian bytes (segmented SDO).
        for (int i = 0; i < size; ++i) o.default_text += static_cast<char>((v >> (8 * i)) & 0xFFU);
      } else {
        o.default_value = static_cast<std::uint32_t>(v);
      }
    }
    o.value = o.default_value;
    o.text = o.default_text;
    od.push_back(std::move(o));
  }
  out = std::move(od);
  return {};
}

}  // namespace can::config
