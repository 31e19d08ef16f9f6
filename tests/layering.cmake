# The layers (docs/architecture.md): each folder may include its own headers and those of the
# layers below it, never above; the backends (sim/, drivers/) implement robot/ and only the
# experiment layer and the front ends see them. Fails naming every offending include.
#
#   tools/ (CLI11 glue)   python/ (bindings)
#          \                 /
#           experiment/            (no CLI11, nothing of tools/)
#          /     |      \
#   attention/  sim/  drivers/
#       |        \      /
#   perception/   robot/
#        \         /
#         common/
file(GLOB_RECURSE perception ${ROOT}/perception/*.cpp ${ROOT}/perception/*.hpp)
file(GLOB_RECURSE attention ${ROOT}/attention/*.cpp ${ROOT}/attention/*.hpp)
file(GLOB_RECURSE common ${ROOT}/common/*.cpp ${ROOT}/common/*.hpp)
file(GLOB_RECURSE robot ${ROOT}/robot/*.cpp ${ROOT}/robot/*.hpp)
file(GLOB_RECURSE sim ${ROOT}/sim/*.cpp ${ROOT}/sim/*.hpp)
file(GLOB_RECURSE drivers ${ROOT}/drivers/*.cpp ${ROOT}/drivers/*.hpp)
file(GLOB_RECURSE experiment ${ROOT}/experiment/*.cpp ${ROOT}/experiment/*.hpp)
file(GLOB_RECURSE python ${ROOT}/python/src/*.cpp ${ROOT}/python/src/*.hpp)

set(bad "")
# check(FILES REGEX WHY): every #include of FILES matching REGEX is an error.
function(check files regex why)
  foreach(f ${files})
    file(STRINGS ${f} lines REGEX "^#include")
    foreach(l ${lines})
      if(l MATCHES "${regex}")
        list(APPEND bad "${f}: ${l} (${why})")
      endif()
    endforeach()
  endforeach()
  set(bad "${bad}" PARENT_SCOPE)
endfunction()

set(backend "avsa/sim/|avsa/drivers/|mujoco|GL/|osmesa|alsa/|libserialport|modbus")
set(above_libraries "avsa/experiment/|CLI/|cli_main|commands.hpp")
check("${common}" "avsa/(robot|sim|drivers|vision|audio|attention|experiment)/"
      "common/ is the bottom layer")
check("${robot}" "avsa/(sim|drivers|vision|audio|attention|experiment)/|mujoco|CLI/"
      "robot/ is the I/O contract: it sees only common/")
check("${perception}" "${backend}|avsa/attention/|${above_libraries}"
      "perception sees the robot only through robot/")
check("${attention}" "${backend}|${above_libraries}"
      "attention sees the robot only through robot/")
check("${sim}" "avsa/(drivers|vision|audio|attention)/|${above_libraries}"
      "sim implements robot/")
check("${drivers}" "avsa/(sim|vision|audio|attention)/|${above_libraries}"
      "drivers implement robot/")
check("${experiment}" "CLI/|cli_main|commands.hpp|tools/" "the experiment layer has no CLI")
check("${python}" "CLI/|cli_main|commands.hpp|tools/|_command.hpp"
      "the Python module stands on the experiment layer, not on the CLI")

# The Python module links the experiment layer, not the CLI's libraries.
file(READ ${ROOT}/python/CMakeLists.txt python_cmake)
if(python_cmake MATCHES "avsa_cli|CLI11")
  list(APPEND bad "python/CMakeLists.txt: links the CLI (avsa_cli or CLI11)")
endif()

if(bad)
  string(REPLACE ";" "\n" bad "${bad}")
  message(FATAL_ERROR "includes across the layers:\n${bad}")
endif()
message(STATUS "every layer includes only its own headers and those below it (${ROOT})")
