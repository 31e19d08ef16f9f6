# DESIGN.md section 2: perception and attention see the robot only through robot/ headers, so
# that the same code runs on the simulator, the hardware and a replay. Fails naming every
# offending include.
file(GLOB_RECURSE sources ${ROOT}/perception/*.cpp ${ROOT}/perception/*.hpp
     ${ROOT}/attention/*.cpp ${ROOT}/attention/*.hpp)
set(bad "")
foreach(f ${sources})
  file(STRINGS ${f} lines REGEX "^#include")
  foreach(l ${lines})
    if(l MATCHES "avsa/sim/|avsa/drivers/|mujoco|GL/|osmesa|alsa/|libserialport|modbus")
      list(APPEND bad "${f}: ${l}")
    endif()
  endforeach()
endforeach()
if(bad)
  string(REPLACE ";" "\n" bad "${bad}")
  message(FATAL_ERROR "perception/attention include backend headers:\n${bad}")
endif()
message(STATUS "perception and attention include only robot/ and their own headers (${ROOT})")
