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
