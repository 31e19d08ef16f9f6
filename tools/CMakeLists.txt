configure_file(src/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/avsa/version.hpp @ONLY)

add_library(avsa_tools
  src/render_command.cpp
  src/image_io.cpp
  src/parse.cpp
  src/audio_sim_command.cpp
  src/vision_command.cpp
  src/audio_command.cpp
  src/run_command.cpp
  src/run_report.cpp
  src/staged_output.cpp
  src/sweep_plan.cpp
  src/sweep_exec.cpp
  src/sweep_report.cpp
  src/sweep_command.cpp
  src/environment.cpp
)
target_include_directories(avsa_tools
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(avsa_tools
  PUBLIC avsa_attention avsa_audio avsa_vision avsa_sim avsa_robot CLI11::CLI11 nlohmann_json::nlohmann_json opencv_imgcodecs
         opencv_imgproc opencv_videoio spdlog::spdlog
  PRIVATE avsa_warnings)

add_executable(avsa src/main.cpp)
target_link_libraries(avsa PRIVATE avsa_tools avsa_warnings mujoco::mujoco)
if(AVSA_HAVE_DRIVERS)
  target_link_libraries(avsa_tools PUBLIC avsa_drivers)
  target_compile_definitions(avsa_tools PUBLIC AVSA_HAVE_DRIVERS)
endif()
