avsa_add_test(avsa_drivers_tests
  SOURCES visca_test.cpp modbus_test.cpp video_test.cpp alsa_test.cpp hardware_test.cpp
  LIBS avsa_drivers avsa_attention opencv_imgproc)

avsa_add_test(avsa_conformance_tests
  SOURCES conformance_test.cpp
  LIBS avsa_drivers avsa_sim opencv_imgproc)
