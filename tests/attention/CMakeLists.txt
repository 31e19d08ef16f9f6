avsa_add_test(avsa_attention_tests
  SOURCES gaze_test.cpp attention_test.cpp teacher_test.cpp stereo_render_test.cpp vision_render_test.cpp
  LIBS avsa_attention avsa_sim opencv_features2d opencv_imgcodecs)
