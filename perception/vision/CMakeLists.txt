add_library(avsa_vision
  src/cell_model.cpp
  src/corners.cpp
  src/cell_buffers.cpp
  src/gabor_fft.cpp
  src/graph_matching.cpp
  src/graph_extraction.cpp
  src/stereo.cpp
  src/stereo_clusters.cpp
  src/object_model.cpp
  src/evaluation.cpp
)
add_library(avsa::vision ALIAS avsa_vision)
target_include_directories(avsa_vision PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(avsa_vision
  PUBLIC avsa_robot opencv_core
  PRIVATE avsa_warnings yaml-cpp opencv_imgproc Threads::Threads)
