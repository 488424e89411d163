# Strict warnings, as errors, for the project's own targets only (dependencies' headers come in
# through imported targets and are treated as system headers).
add_library(ivpf_warnings INTERFACE)
target_compile_options(ivpf_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion -Wdouble-promotion
  -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual
  -Wimplicit-fallthrough -Wformat=2 -Werror)

# Attach to a target: ivpf_strict(target)
function(ivpf_strict target)
  target_link_libraries(${target} PRIVATE ivpf_warnings)
endfunction()

# The control cycle's libraries (kinematics, ivpf, hal, firmware_cycle, firmware_executive) at -O3
# in the optimised builds: measured by bench_cycle in one process, the crowded full cycle is ~8 %
# faster than at -O2 (docs/performance.md). IEEE semantics are unchanged (no -ffast-math); the sanitizer and fuzz
# builds keep their own -O level. Called as ivpf_cycle_path(target).
function(ivpf_cycle_path target)
  if(NOT IVPF_SANITIZE AND NOT IVPF_FUZZ)
    target_compile_options(${target} PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O3>)
  endif()
endfunction()

# One of the project's static libraries: its sources, include/ of the calling directory as its
# public headers, its dependencies, the strict warnings, and with CYCLE_PATH ivpf_cycle_path().
#   ivpf_library(NAME [ALIAS ivpf::x] [CYCLE_PATH] SOURCES src... [PUBLIC dep...] [PRIVATE dep...])
function(ivpf_library name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "CYCLE_PATH" "ALIAS" "SOURCES;PUBLIC;PRIVATE")
  add_library(${name} STATIC ${arg_SOURCES})
  if(arg_ALIAS)
    add_library(${arg_ALIAS} ALIAS ${name})
  endif()
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  if(arg_PUBLIC)
    target_link_libraries(${name} PUBLIC ${arg_PUBLIC})
  endif()
  if(arg_PRIVATE)
    target_link_libraries(${name} PRIVATE ${arg_PRIVATE})
  endif()
  ivpf_strict(${name})
  if(arg_CYCLE_PATH)
    ivpf_cycle_path(${name})
  endif()
endfunction()
