add_library(avsa_attention
  src/gaze.cpp
  src/knowledge.cpp
  src/attention.cpp
  src/attention_map.cpp
  src/recognizers.cpp
  src/teachers.cpp
  src/vision_events.cpp
  src/loop.cpp
)
add_library(avsa::attention ALIAS avsa_attention)
target_include_directories(avsa_attention PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(avsa_attention
  PUBLIC avsa_audio avsa_vision avsa_robot nlohmann_json::nlohmann_json opencv_core
  PRIVATE avsa_warnings yaml-cpp opencv_imgproc opencv_imgcodecs)
