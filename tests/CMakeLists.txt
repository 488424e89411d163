# Test support shared by every suite: the CppUTest runner main and the allocation counter.
add_library(ivpf_test_support STATIC support/runner_main.cpp support/alloc_counter.cpp)
target_include_directories(ivpf_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(ivpf_test_support PUBLIC CppUTest)
target_compile_options(ivpf_test_support PRIVATE -Wall -Wextra -Werror)

ivpf_add_test(NAME test_support SOURCES support/test_support_selftest.cpp)

# One directory per room; each registers its own suites.
foreach(room kinematics ivpf hal can firmware sim_host browser fuzz valgrind package systemd)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${room}/CMakeLists.txt)
    add_subdirectory(${room})
  endif()
endforeach()
if(IVPF_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
