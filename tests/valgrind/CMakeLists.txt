# Valgrind memcheck of the control cycle against the in-memory HAL (label valgrind,
# docs/reliability.md). Not in sanitizer builds (ASan and valgrind exclude each other) nor in the
# cross build (valgrind under qemu-user is not a thing).
if(IVPF_SANITIZE OR CMAKE_CROSSCOMPILING OR NOT TARGET ivpf::ivpf)
  return()
endif()
find_program(IVPF_VALGRIND valgrind)
add_executable(cycle_memcheck cycle_memcheck.cpp)
target_link_libraries(cycle_memcheck PRIVATE ivpf::ivpf ivpf::hal)
ivpf_strict(cycle_memcheck)
if(IVPF_VALGRIND)
  add_test(NAME valgrind_cycle_memcheck
    COMMAND ${IVPF_VALGRIND} --tool=memcheck --error-exitcode=99 --leak-check=full
            --show-leak-kinds=all --errors-for-leak-kinds=definite,indirect,possible
            --track-origins=yes
            $<TARGET_FILE:cycle_memcheck> 3000)
  set_tests_properties(valgrind_cycle_memcheck PROPERTIES LABELS valgrind TIMEOUT 600)
else()
  message(WARNING "valgrind not found: valgrind_cycle_memcheck not registered (scripts/install-deps --tools)")
endif()

# The firmware's ControlCycle itself (start-up, fault, stop, recovery) under memcheck.
if(TARGET ivpf::firmware)
  add_executable(firmware_memcheck firmware_memcheck.cpp)
  target_link_libraries(firmware_memcheck PRIVATE ivpf::firmware)
  ivpf_strict(firmware_memcheck)
  if(IVPF_VALGRIND)
    add_test(NAME valgrind_firmware_memcheck
      COMMAND ${IVPF_VALGRIND} --tool=memcheck --error-exitcode=99 --leak-check=full
              --show-leak-kinds=all --errors-for-leak-kinds=definite,indirect,possible
              --track-origins=yes
              $<TARGET_FILE:firmware_memcheck> 3000)
    set_tests_properties(valgrind_firmware_memcheck PROPERTIES LABELS valgrind TIMEOUT 600)
  endif()
endif()
