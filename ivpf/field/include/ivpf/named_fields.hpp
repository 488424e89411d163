#pragma once
// The one helper behind every parameter name table (set_/get_parameter in the field,
// set_/get_safety_parameter in ivpf/safety, set_/get_route_parameter in ivpf/route): each name a
// double, an int (set from the rounded value, within a bound) or a flag (set: value != 0; read: 0
// or 1) of the parameter struct. Header-only, constexpr tables, no heap, noexcept.
#include <cmath>
#include <cstddef>
#include <cstring>

namespace ivpf {

template <typename P>
struct NamedField {
  constexpr NamedField(const char* n, double P::*f) : name{n}, number{f} {}
  constexpr NamedField(const char* n, int P::*f) : name{n}, integer{f} {}
  constexpr NamedField(const char* n, bool P::*f) : name{n}, flag{f} {}
  const char* name;
  double P::*number = nullptr;
  int P::*integer = nullptr;
  bool P::*flag = nullptr;
};

// The table's names in its order, then nullptr (what *_parameter_names() return).
template <typename P, std::size_t N>
struct FieldNames {
  const char* names[N + 1]{};
  constexpr explicit FieldNames(const NamedField<P> (&table)[N]) {
    for (std::size_t i = 0; i < N; ++i) names[i] = table[i].name;
    names[N] = nullptr;
  }
};

// False for an unknown name, a value that is not finite, or an int's value not below int_bound in
// magnitude.
template <typename P, std::size_t N>
bool set_named(const NamedField<P> (&table)[N], P& p, const char* name, double value, double int_bound) noexcept {
  if (name == nullptr || !std::isfinite(value)) return false;
  for (const NamedField<P>& f : table) {
    if (std::strcmp(f.name, name) != 0) continue;
    if (f.number != nullptr) {
      p.*f.number = value;
    } else if (f.integer != nullptr) {
      if (!(std::abs(value) < int_bound)) return false;
      p.*f.integer = static_cast<int>(std::lround(value));
    } else {
      p.*f.flag = value != 0.0;
    }
    return true;
  }
  return false;
}

template <typename P, std::size_t N>
bool get_named(const NamedField<P> (&table)[N], const P& p, const char* name, double& value) noexcept {
  if (name == nullptr) return false;
  for (const NamedField<P>& f : table) {
    if (std::strcmp(f.name, name) != 0) continue;
    if (f.number != nullptr) {
      value = p.*f.number;
    } else if (f.integer != nullptr) {
      value = p.*f.integer;
    } else {
      value = p.*f.flag ? 1.0 : 0.0;
    }
    return true;
  }
  return false;
}

}  // namespace ivpf
