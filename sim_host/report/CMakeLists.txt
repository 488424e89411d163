# sim::report: what a run gives to read: its metrics (RunMetrics, the one place they are computed),
# the result JSON (nlohmann-json), the CSV series, the gnuplot figures and the interactive HTML
# replay. three.js is not part of the build; the replay writer reads Debian's libjs-three when it
# writes a page (scripts/install-deps installs it).
#
# The replay page's style sheet and script are assets/replay.css and assets/replay.js, compiled in
# as replay_page_style() and replay_page_script(). The script reads the JSON that replay.cpp embeds
# (element #replay-data), builds the scene with three.js (global THREE, inlined before it) and
# exposes a read-only window.replayState for tests. URL parameters: ?t=SECONDS starts at that
# time, ?play=1 starts playing, ?speed=X sets the speed.
set(_assets ${CMAKE_CURRENT_SOURCE_DIR}/assets/replay.css ${CMAKE_CURRENT_SOURCE_DIR}/assets/replay.js)
set(_page ${CMAKE_CURRENT_BINARY_DIR}/replay_page.cpp)
add_custom_command(
  OUTPUT ${_page}
  COMMAND ${CMAKE_COMMAND} -DOUT=${_page}
          "-DASSETS=replay_page_style=${CMAKE_CURRENT_SOURCE_DIR}/assets/replay.css;replay_page_script=${CMAKE_CURRENT_SOURCE_DIR}/assets/replay.js"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${_assets} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  COMMENT "Embedding the replay page's assets"
  VERBATIM)

ivpf_library(sim_report ALIAS sim::report
  SOURCES src/run_metrics.cpp src/result_json.cpp src/series_csv.cpp src/plots.cpp src/replay.cpp src/replay_json.cpp ${_page}
  PUBLIC sim::world nlohmann_json::nlohmann_json)
