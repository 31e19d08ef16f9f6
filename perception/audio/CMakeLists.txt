add_library(avsa_audio
  src/audition.cpp
  src/broadband.cpp
  src/direction_model.cpp
  src/noise_cancellation.cpp
  src/pitch_grouping.cpp
  src/peaks.cpp
  src/stft.cpp
  src/tracking.cpp
)
add_library(avsa::audio ALIAS avsa_audio)
target_include_directories(avsa_audio PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(avsa_audio
  PUBLIC avsa_robot
  PRIVATE avsa_warnings)
