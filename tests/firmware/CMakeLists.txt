# firmware: one folder per library (firmware/cycle, firmware/executive, firmware/config, firmware/command, firmware/app), one test
# executable per folder; rig.hpp is the cycle's world of hal's in-memory bus and feed they share.
foreach(part cycle executive config command ctl app)
  if(TARGET firmware_${part})
    add_subdirectory(${part})
  endif()
endforeach()
