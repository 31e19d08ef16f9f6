avsa_add_test(avsa_drivers_tests
  SOURCES visca_test.cpp modbus_test.cpp video_test.cpp alsa_test.cpp hardware_test.cpp
  LIBS avsa_drivers avsa_attention opencv_imgproc)
