# Hardware drivers: built only where their libraries are (tools/setup.sh installs them).
pkg_check_modules(SERIALPORT IMPORTED_TARGET libserialport)
pkg_check_modules(MODBUS IMPORTED_TARGET libmodbus)
pkg_check_modules(ALSA IMPORTED_TARGET alsa)
if(NOT SERIALPORT_FOUND OR NOT MODBUS_FOUND OR NOT ALSA_FOUND)
  message(STATUS "libserialport, libmodbus or ALSA missing: no hardware drivers "
                 "(apt install libserialport-dev libmodbus-dev libasound2-dev)")
  return()
endif()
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
