# Hardware drivers: built only where their libraries are (tools/setup.sh installs them).
pkg_check_modules(SERIALPORT IMPORTED_TARGET libserialport)
if(NOT SERIALPORT_FOUND)
  message(STATUS "libserialport not found: no hardware drivers (apt install libserialport-dev)")
  return()
endif()
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET libmodbus)
pkg_check_modules(ALSA REQUIRED IMPORTED_TARGET alsa)
add_library(avsa_drivers
  src/visca.cpp
  src/visca_camera.cpp
  src/modbus_motors.cpp
  src/video_cameras.cpp
  src/alsa_microphones.cpp
  src/hardware_robot.cpp
)
add_library(avsa::drivers ALIAS avsa_drivers)
target_include_directories(avsa_drivers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(avsa_drivers
  PUBLIC avsa_robot opencv_videoio
  PRIVATE avsa_warnings PkgConfig::SERIALPORT PkgConfig::MODBUS PkgConfig::ALSA Threads::Threads opencv_imgproc)
set(AVSA_HAVE_DRIVERS ON PARENT_SCOPE)
