# The Python module: the compiled extension avsa._avsa and the pure-Python package python/avsa,
# assembled in the build tree (PYTHONPATH=build/release/python) and installed by cmake --install.
# The interpreter is Debian's /usr/bin/python3 (its python3-numpy and python3-pytest), not one
# that happens to come first on PATH.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG REQUIRED)

set(AVSA_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)
pybind11_add_module(_avsa MODULE NO_EXTRAS
  src/module.cpp
  src/conversions.cpp
  src/audition_bindings.cpp
  src/vision_bindings.cpp
  src/scenario_bindings.cpp
  src/environment_bindings.cpp)
target_link_libraries(_avsa PRIVATE avsa_experiment avsa_warnings)
set_target_properties(_avsa PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${AVSA_PYTHON_DIR}/avsa
                                       CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

# The pure-Python files next to the extension, refreshed at every build.
set(AVSA_PY_FILES __init__.py env.py spaces.py _avsa.pyi py.typed)
set(AVSA_PY_OUTPUTS)
foreach(f IN LISTS AVSA_PY_FILES)
  add_custom_command(OUTPUT ${AVSA_PYTHON_DIR}/avsa/${f}
                     COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/avsa/${f}
                             ${AVSA_PYTHON_DIR}/avsa/${f}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/avsa/${f})
  list(APPEND AVSA_PY_OUTPUTS ${AVSA_PYTHON_DIR}/avsa/${f})
endforeach()
# Where the registered environments' scenarios are (avsa.make("avsa/FluteViolin-v0")).
set(AVSA_SCENARIOS_DIR ${CMAKE_SOURCE_DIR}/scenarios)
configure_file(avsa/_paths.py.in ${AVSA_PYTHON_DIR}/avsa/_paths.py @ONLY)
add_custom_target(avsa_python_package ALL DEPENDS ${AVSA_PY_OUTPUTS})
add_dependencies(_avsa avsa_python_package)

# cmake --install: into the interpreter's site-packages for packages of this prefix
# (/usr/local/lib/python3/dist-packages on Debian, which /usr/bin/python3 searches).
set(AVSA_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "Where cmake --install puts the avsa package, relative to the prefix")
install(TARGETS _avsa LIBRARY DESTINATION ${AVSA_PYTHON_INSTALL_DIR}/avsa COMPONENT python)
foreach(f IN LISTS AVSA_PY_FILES)
  install(FILES avsa/${f} DESTINATION ${AVSA_PYTHON_INSTALL_DIR}/avsa COMPONENT python)
endforeach()
install(FILES ${AVSA_PYTHON_DIR}/avsa/_paths.py DESTINATION ${AVSA_PYTHON_INSTALL_DIR}/avsa
        COMPONENT python)

if(AVSA_BUILD_TESTS)
  # pytest (Debian's python3-pytest), with the package from the build tree and the CLI whose
  # output the bindings must reproduce.
  add_test(NAME Python.pytest
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(Python.pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${AVSA_PYTHON_DIR};AVSA_CLI=$<TARGET_FILE:avsa>;AVSA_ROOT=${CMAKE_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1"
    TIMEOUT 1800 LABELS python)
endif()
