configure_file(src/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/avsa/version.hpp @ONLY)

# `avsa audio` and what every command shares: small enough in its libraries for the `avsa`
# executable, which runs audio itself and hands every other command to avsa-full.
add_library(avsa_audio_cli
  src/audio_command.cpp
  src/png_encode.cpp
  src/cli_main.cpp
  src/staged_output.cpp
)
target_include_directories(avsa_audio_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(avsa_audio_cli
  PUBLIC avsa_audio avsa_robot CLI11::CLI11 nlohmann_json::nlohmann_json opencv_imgproc
         opencv_core spdlog::spdlog PNG::PNG
  PRIVATE avsa_warnings)

add_library(avsa_tools
  src/render_command.cpp
  src/image_io.cpp
  src/parse.cpp
  src/audio_sim_command.cpp
  src/vision_command.cpp
  src/run_command.cpp
  src/run_report.cpp
  src/sweep_plan.cpp
  src/sweep_exec.cpp
  src/sweep_report.cpp
  src/sweep_command.cpp
  src/environment.cpp
)
target_include_directories(avsa_tools
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(avsa_tools
  PUBLIC avsa_audio_cli avsa_attention avsa_audio avsa_vision avsa_sim avsa_robot CLI11::CLI11 nlohmann_json::nlohmann_json opencv_imgcodecs
         opencv_imgproc opencv_videoio spdlog::spdlog
  PRIVATE avsa_warnings)

add_executable(avsa-full src/main.cpp)
target_link_libraries(avsa-full PRIVATE avsa_tools avsa_warnings mujoco::mujoco)
add_executable(avsa src/main_dispatch.cpp)
# Only the libraries audition's objects use (the static libraries name more).
target_link_options(avsa PRIVATE -Wl,--as-needed)
target_link_libraries(avsa PRIVATE avsa_audio_cli avsa_warnings)
add_dependencies(avsa avsa-full)
if(AVSA_HAVE_DRIVERS)
  target_link_libraries(avsa_tools PUBLIC avsa_drivers)
  target_compile_definitions(avsa_tools PUBLIC AVSA_HAVE_DRIVERS)
endif()
