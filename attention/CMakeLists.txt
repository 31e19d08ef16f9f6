add_library(avsa_attention
  src/gaze.cpp
)
add_library(avsa::attention ALIAS avsa_attention)
target_include_directories(avsa_attention PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(avsa_attention
  PUBLIC avsa_audio avsa_vision avsa_robot
  PRIVATE avsa_warnings)
