# One test program per library target. Tests that render run headless: DISPLAY is removed from
# their environment so that nothing can reach an X server by accident.
function(avsa_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main GTest::gmock
                                        avsa_warnings)
  target_compile_definitions(${name} PRIVATE AVSA_MODELS_DIR="${AVSA_MODELS_DIR}")
  gtest_discover_tests(${name}
    DISCOVERY_MODE PRE_TEST
    PROPERTIES ENVIRONMENT_MODIFICATION "DISPLAY=unset:")
endfunction()

if(AVSA_HAVE_DRIVERS)
  add_subdirectory(fuzz)
endif()
if(AVSA_FUZZ)
  # The fuzz preset (clang-14, ASan + UBSan) is CI's sanitizer job: the fuzz targets and the
  # libraries' unit tests; the CLI's end-to-end tests (tests/tools) run in the other presets.
  foreach(dir common robot sim vision audio attention)
    add_subdirectory(${dir})
  endforeach()
  if(AVSA_HAVE_DRIVERS)
    add_subdirectory(drivers)
  endif()
  return()
endif()
add_subdirectory(common)
add_subdirectory(robot)
add_subdirectory(sim)
add_subdirectory(tools)
add_subdirectory(vision)
add_subdirectory(audio)
add_subdirectory(attention)
if(AVSA_HAVE_DRIVERS)
  add_subdirectory(drivers)
endif()

# Layering (docs/architecture.md): each layer includes only its own headers and those below it.
add_test(NAME Layering.EachLayerIncludesOnlyTheLayersBelowIt
         COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/layering.cmake)
# docs/architecture.md names only files of the checkout, and no file cites the starting design.
add_test(NAME Docs.FileIndexExistsAndNoFileCitesTheStartingDesign
         COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/docs/architecture_paths.cmake)
# The examples of docs/sweeps.md, docs/python.md and README.md's sweep and Python example, run
# as written (every sh and python block) with the build's avsa and Python module.
if(AVSA_BUILD_PYTHON)
  add_test(NAME Docs.ExamplesRunAsWritten
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs/run_examples.py
                   ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
  set_tests_properties(Docs.ExamplesRunAsWritten PROPERTIES TIMEOUT 1800 LABELS python)
endif()
