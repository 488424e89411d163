# Writes OUT, a C++ source that defines, in namespace sim::report, one function per asset returning
# its bytes as a NUL-terminated string:
#   cmake -DOUT=file.cpp "-DASSETS=function=path;function=path|path|path" -P embed_assets.cmake
# An asset named by several paths (separated by |) is their bytes one after the other, in order.
# The bytes are written as a character array, so any file content is kept exactly.
set(text "// Generated from sim_host/report/assets/ by sim_host/report/embed_assets.cmake: do not edit.\n")
string(APPEND text "namespace sim::report {\nnamespace {\n")
set(functions "")
foreach(asset IN LISTS ASSETS)
  string(REGEX MATCH "^([A-Za-z_][A-Za-z0-9_]*)=(.+)$" matched "${asset}")
  if(NOT matched)
    message(FATAL_ERROR "embed_assets: '${asset}' is not FUNCTION=PATH")
  endif()
  set(function ${CMAKE_MATCH_1})
  string(REPLACE "|" ";" paths "${CMAKE_MATCH_2}")
  set(hex "")
  foreach(path IN LISTS paths)
    file(READ "${path}" part HEX)
    string(APPEND hex "${part}")
  endforeach()
  string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
  string(REGEX REPLACE "(0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,)" "\\1\n" bytes "${bytes}")
  string(APPEND text "constexpr unsigned char k_${function}[] = {\n${bytes}0x00};\n")
  string(APPEND functions "const char* ${function}() noexcept { return reinterpret_cast<const char*>(k_${function}); }\n")
endforeach()
string(APPEND text "}  // namespace\n\n${functions}\n}  // namespace sim::report\n")
file(WRITE "${OUT}.tmp" "${text}")
file(COPY_FILE "${OUT}.tmp" "${OUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUT}.tmp")
