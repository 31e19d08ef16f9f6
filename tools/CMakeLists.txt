# The avsa command line: CLI11 glue over the experiment layer (experiment/), nothing else.
configure_file(src/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/avsa/version.hpp @ONLY)

# `avsa audio` and what both executables share: the `avsa` executable runs audio itself and
# links only what audition's objects use.
add_library(avsa_cli_core
  src/audio_command.cpp
  src/cli_main.cpp
)
target_include_directories(avsa_cli_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(avsa_cli_core
  PUBLIC avsa_experiment CLI11::CLI11 spdlog::spdlog
  PRIVATE avsa_warnings)

add_library(avsa_cli
  src/audio_sim_command.cpp
  src/render_command.cpp
  src/run_command.cpp
  src/sweep_command.cpp
  src/vision_command.cpp
)
target_include_directories(avsa_cli
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(avsa_cli PUBLIC avsa_cli_core PRIVATE avsa_warnings)

add_executable(avsa-full src/main.cpp)
target_link_libraries(avsa-full PRIVATE avsa_cli avsa_warnings mujoco::mujoco)
add_executable(avsa src/main_dispatch.cpp)
# Only the libraries audition's objects use (the static libraries name more).
target_link_options(avsa PRIVATE -Wl,--as-needed)
target_link_libraries(avsa PRIVATE avsa_cli_core avsa_warnings)
add_dependencies(avsa avsa-full)
