add_library(avsa_robot
  src/types.cpp
  src/frames.cpp
  src/sphere_head.cpp
  src/wav.cpp
  src/kinematics.cpp
  src/session.cpp
  src/image_file.cpp
)
add_library(avsa::robot ALIAS avsa_robot)
target_include_directories(avsa_robot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(avsa_robot
  PUBLIC avsa_common Eigen3::Eigen opencv_core yaml-cpp
  PRIVATE avsa_warnings PkgConfig::SNDFILE nlohmann_json::nlohmann_json opencv_imgcodecs
          opencv_imgproc)
