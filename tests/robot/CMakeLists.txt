avsa_add_test(avsa_robot_tests
  SOURCES frames_test.cpp types_test.cpp wav_test.cpp session_test.cpp
  LIBS avsa_robot PkgConfig::SNDFILE)
