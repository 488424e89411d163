# hal::base (namespace hal): the base types every room uses: hal::Result / hal::Error (the one
# error idiom of start-up code), hal::EnumNames (the one name table of every enum), hal::SplitMix64
# (the one portable generator). Header-only, constexpr or inline; the cycle path may use them.
add_library(hal_base INTERFACE)
add_library(hal::base ALIAS hal_base)
target_include_directories(hal_base INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
