# sim::report: what a run gives to read: its metrics (RunMetrics, the one place they are computed),
# the result JSON (nlohmann-json), the CSV series, the gnuplot figures and the interactive HTML
# replay. three.js is not part of the build; the replay writer reads Debian's libjs-three when it
# writes a page (scripts/install-deps installs it).
#
# The replay page's style sheet is assets/replay.css, compiled in as replay_page_style(). Its script
# is three files run as one function scope, in this order, compiled in as replay_page_script() (their
# bytes one after the other; replay.cpp wraps them in one strict-mode function):
#   assets/replay_scene.js     the recorded data, the DOM, the three.js scene, the legend, the info panel
#   assets/replay_timeline.js  the frame update, playback, the distance plot
#   assets/replay_main.js      layout, the animation loop, the self-check, window.replayState
# The script reads the JSON that replay.cpp embeds
# (element #replay-data), builds the scene with three.js (global THREE, inlined before it) and
# exposes a read-only window.replayState for tests. URL parameters: ?t=SECONDS starts at that
# time, ?play=1 starts playing, ?speed=X sets the speed.
set(_a ${CMAKE_CURRENT_SOURCE_DIR}/assets)
set(_script ${_a}/replay_scene.js ${_a}/replay_timeline.js ${_a}/replay_main.js)
set(_assets ${_a}/replay.css ${_script})
list(JOIN _script "|" _script_paths)
set(_page ${CMAKE_CURRENT_BINARY_DIR}/replay_page.cpp)
add_custom_command(
  OUTPUT ${_page}
  COMMAND ${CMAKE_COMMAND} -DOUT=${_page}
          "-DASSETS=replay_page_style=${_a}/replay.css;replay_page_script=${_script_paths}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${_assets} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  COMMENT "Embedding the replay page's assets"
  VERBATIM)

ivpf_library(sim_report ALIAS sim::report
  SOURCES src/run_metrics.cpp src/result_json.cpp src/series_csv.cpp src/plots.cpp src/replay.cpp src/replay_json.cpp ${_page}
  PUBLIC sim::world nlohmann_json::nlohmann_json)
