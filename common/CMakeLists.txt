# What every avsa library shares, below the robot's I/O contract: the error type, YAML field
# reading, atomic file writes, interrupts, progress lines, the SIMD attribute and FFTW with its
# planner lock.
add_library(avsa_common
  src/atomic_file.cpp
  src/fftw.cpp
  src/interrupt.cpp
  src/progress.cpp
  src/seed.cpp
  src/yaml_reader.cpp
)
add_library(avsa::common ALIAS avsa_common)
target_include_directories(avsa_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(avsa_common
  PUBLIC yaml-cpp PkgConfig::FFTW3 fftw3f_threads
  PRIVATE avsa_warnings)
