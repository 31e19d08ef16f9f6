avsa_add_test(avsa_sim_tests
  SOURCES world_test.cpp renderer_test.cpp acoustics_test.cpp
  LIBS avsa_sim mujoco::mujoco opencv_imgproc PkgConfig::SNDFILE)
