# The replay in a real browser (label `browser`): headless Chromium (Debian's chromium)
# driven by Node.js over the DevTools pipe, no npm packages. Needs ivpf-sim (the simulator build).
# The arm with the fine hand has 9 bodies (base, shoulder, upper arm, forearm, two wrists, palm,
# two fingers).
if(NOT TARGET ivpf-sim)
  return()
endif()
set(_replay_browser ${CMAKE_CURRENT_SOURCE_DIR}/run_replay_browser_test.sh)
# Static II: the wall and sphere A, IVPF.
add_test(NAME replay_browser_static_2
         COMMAND ${_replay_browser} $<TARGET_FILE:ivpf-sim> ${PROJECT_SOURCE_DIR}/scenarios/paper_static_2.yaml
                 ivpf ${CMAKE_CURRENT_BINARY_DIR}/static_2 9 2)
# Dynamic II: one moving sphere (index 0), open-loop RRT*, which runs into it.
add_test(NAME replay_browser_dynamic_2
         COMMAND ${_replay_browser} $<TARGET_FILE:ivpf-sim> ${PROJECT_SOURCE_DIR}/scenarios/paper_dynamic_2.yaml
                 rrt ${CMAKE_CURRENT_BINARY_DIR}/dynamic_2 9 1 0)
# The cell: a wall and a post as cell shapes, a tool-only keep-out zone; no sensed obstacle. The
# page's self-check counts the drawn plane, shapes and zones against the run's cell.
add_test(NAME replay_browser_cell_wall
         COMMAND ${_replay_browser} $<TARGET_FILE:ivpf-sim> ${PROJECT_SOURCE_DIR}/scenarios/cell_wall.yaml
                 ivpf ${CMAKE_CURRENT_BINARY_DIR}/cell_wall 9 0)
set_tests_properties(replay_browser_static_2 replay_browser_dynamic_2 replay_browser_cell_wall PROPERTIES
                     LABELS browser TIMEOUT 180 RUN_SERIAL TRUE)
