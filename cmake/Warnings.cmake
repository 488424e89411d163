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

# The control cycle's libraries (kinematics, ivpf, hal, firmware_core) at -O3 in the optimised
# builds: measured by bench_cycle in one process, the crowded full cycle is ~8 % faster than at -O2
# (docs/performance.md). IEEE semantics are unchanged (no -ffast-math); the sanitizer and fuzz
# builds keep their own -O level. Called as ivpf_cycle_path(target).
function(ivpf_cycle_path target)
  if(NOT IVPF_SANITIZE AND NOT IVPF_FUZZ)
    target_compile_options(${target} PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O3>)
  endif()
endfunction()
