avsa_add_test(avsa_sim_tests
  SOURCES world_test.cpp renderer_test.cpp acoustics_test.cpp sim_robot_test.cpp
          head_model_test.cpp scenario_test.cpp scenario_timeline_test.cpp sound_truth_test.cpp dsp_test.cpp camera_model_test.cpp
          real_sounds_test.cpp lighting_test.cpp room_model_test.cpp
  LIBS avsa_sim mujoco::mujoco opencv_imgproc PkgConfig::SNDFILE PkgConfig::OSMESA)
target_include_directories(avsa_sim_tests PRIVATE ${CMAKE_SOURCE_DIR}/sim/src)  # white-box: head FIR
