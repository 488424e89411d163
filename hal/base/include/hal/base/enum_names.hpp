#pragma once
// The printed names of an enum (what its to_string returns), as one table in the enum's order:
// EnumNames<E::kLast> holds the names of E's enumerators 0, 1, ..., kLast, and its constructor
// takes exactly that many, so that a table cannot miss an enumerator. For the enums of every room
// (the enumerators count from 0 with no gaps): header-only, constexpr, no allocation.
#include <cstddef>
#include <string_view>

namespace hal {

template <auto Last>
class EnumNames {
 public:
  using Enum = decltype(Last);
  static constexpr std::size_t kCount = static_cast<std::size_t>(Last) + 1;

  template <typename... Names>
    requires(sizeof...(Names) == kCount)
  consteval explicit EnumNames(Names... names) : names_{names...} {}

  // The name of `value`; `fallback` for a value past Last (a cast from a stray integer).
  [[nodiscard]] constexpr const char* name(Enum value, const char* fallback = "?") const noexcept {
    const auto i = static_cast<std::size_t>(value);
    return i < kCount ? names_[i] : fallback;
  }

  // The enumerator whose name is `s`; false, and `out` unchanged, for another string.
  constexpr bool parse(std::string_view s, Enum& out) const noexcept {
    for (std::size_t i = 0; i < kCount; ++i) {
      if (s == names_[i]) {
        out = static_cast<Enum>(i);
        return true;
      }
    }
    return false;
  }

 private:
  const char* names_[kCount];
};

}  // namespace hal
