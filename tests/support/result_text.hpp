#pragma once
// hal::Result in the tests: whether a start-up step passed, with the line ivpf-fw would print in
// `err` ("" when it passed), so that a check can compare the text.
#include <string>
#include <utility>

#include "hal/base/result.hpp"

inline bool passed(const hal::Result<>& r, std::string& err) {
  err = r.ok() ? std::string() : r.message();
  return r.ok();
}

template <typename T>
bool assign(hal::Result<T> r, T& out, std::string& err) {
  err = r.ok() ? std::string() : r.message();
  if (r.ok()) out = std::move(r).value();
  return r.ok();
}
