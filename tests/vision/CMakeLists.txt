avsa_add_test(avsa_vision_tests
  SOURCES cell_model_test.cpp graph_matching_test.cpp graph_extraction_test.cpp stereo_test.cpp object_model_test.cpp
  LIBS avsa_vision opencv_imgproc opencv_imgcodecs)
