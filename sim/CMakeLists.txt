add_library(avsa_sim
  src/world.cpp
  src/renderer.cpp
  src/sim_robot.cpp
  src/acoustics.cpp
  src/motor_noise.cpp
  src/source_signal.cpp
  src/room_reverb.cpp
  src/head_filters.cpp
  src/scenario.cpp
  src/scenario_sounds.cpp
  src/scenario_timeline.cpp
  src/polygon.cpp
  src/scene_model.cpp
  src/scenario_player.cpp
  src/camera_model.cpp
  src/midi_length.cpp
  src/real_sounds.cpp
)
add_library(avsa::sim ALIAS avsa_sim)
target_include_directories(avsa_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(avsa_sim
  PUBLIC avsa_robot
  PRIVATE avsa_warnings mujoco::mujoco PkgConfig::OSMESA
          spdlog::spdlog opencv_imgproc PkgConfig::FLUIDSYNTH PkgConfig::GLIB PkgConfig::ESPEAKNG
          PkgConfig::SAMPLERATE)
