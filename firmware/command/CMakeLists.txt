# firmware::command: ivpf-fw's command socket (docs/operate.md): the protocol's parser and
# messages (nlohmann-json) and the server thread's loop. Off the cycle: it allocates, it talks to
# the cycle only through its lock-free goal ring, status buffer and event ring.
ivpf_library(firmware_command ALIAS firmware::command
  SOURCES src/protocol.cpp src/server.cpp
  PUBLIC firmware::executive ivpf::world
  PRIVATE nlohmann_json::nlohmann_json)
