# Valgrind memcheck of the control cycle against the in-memory HAL (label valgrind,
# docs/reliability.md). Not in sanitizer builds (ASan and valgrind exclude each other) nor in the
# cross build (valgrind under qemu-user is not a thing).
if(IVPF_SANITIZE OR CMAKE_CROSSCOMPILING OR NOT TARGET ivpf::ivpf)
  return()
endif()
find_program(IVPF_VALGRIND valgrind)
if(NOT IVPF_VALGRIND)
  message(WARNING "valgrind not found: the memcheck tests are not registered (scripts/install-deps --tools)")
endif()

# ivpf_memcheck_test(NAME source LIBS...): the program, run for 3000 cycles under memcheck.
function(ivpf_memcheck_test name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN})
  ivpf_strict(${name})
  if(IVPF_VALGRIND)
    add_test(NAME valgrind_${name}
      COMMAND ${IVPF_VALGRIND} --tool=memcheck --error-exitcode=99 --leak-check=full
              --show-leak-kinds=all --errors-for-leak-kinds=definite,indirect,possible
              --track-origins=yes
              $<TARGET_FILE:${name}> 3000)
    set_tests_properties(valgrind_${name} PROPERTIES LABELS valgrind TIMEOUT 600)
  endif()
endfunction()

# The controller step loop over the HAL, and the firmware's ControlCycle itself (start-up, fault,
# stop, recovery).
ivpf_memcheck_test(cycle_memcheck cycle_memcheck.cpp ivpf::ivpf ivpf::hal)
if(TARGET firmware::cycle)
  ivpf_memcheck_test(firmware_memcheck firmware_memcheck.cpp firmware::cycle)
endif()
