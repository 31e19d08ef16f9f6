cmake_minimum_required(VERSION 3.25)
project(avsa VERSION 0.1.0 DESCRIPTION "Audio-visual selective-attention testbed" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

option(AVSA_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(AVSA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(AVSA_BUILD_TESTS "Build the GoogleTest suite" ON)
option(AVSA_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(AVSA_FUZZ "Build the libFuzzer targets only (clang; the fuzz preset)" OFF)
# The Python module (python/): needs every library compiled position-independent. Off in the
# sanitizer presets (an instrumented extension cannot load into an uninstrumented interpreter).
option(AVSA_BUILD_PYTHON "Build the Python module avsa (pybind11)" ON)
if(AVSA_BUILD_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

# Every project target gets the same warning set; third-party headers are SYSTEM includes.
add_library(avsa_warnings INTERFACE)
target_compile_options(avsa_warnings INTERFACE -Wall -Wextra -Wpedantic)
# GCC 12 reports a false -Wrestrict inside std::string's operator+ at -O2 and above
# (GCC bug 105329, fixed in GCC 13); it would fire on ordinary string concatenation.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(avsa_warnings INTERFACE -Wno-restrict)
endif()
if(AVSA_WARNINGS_AS_ERRORS)
  target_compile_options(avsa_warnings INTERFACE -Werror)
endif()
# No code here reads errno after a math call; with it kept, GCC cannot vectorise std::sqrt
# (the magnitude of every complex cell). Results are bit-identical.
target_compile_options(avsa_warnings INTERFACE -fno-math-errno)
if(AVSA_SANITIZE)
  target_compile_options(avsa_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                 -fno-sanitize-recover=undefined)
  target_link_options(avsa_warnings INTERFACE -fsanitize=address,undefined)
endif()
if(AVSA_FUZZ)
  # Coverage instrumentation for libFuzzer in every project target.
  target_compile_options(avsa_warnings INTERFACE -fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio highgui)
find_package(mujoco 2.2 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3 fftw3f)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(FLUIDSYNTH REQUIRED IMPORTED_TARGET fluidsynth)
pkg_check_modules(GLIB REQUIRED IMPORTED_TARGET glib-2.0)
pkg_check_modules(ESPEAKNG REQUIRED IMPORTED_TARGET espeak-ng)
pkg_check_modules(SAMPLERATE REQUIRED IMPORTED_TARGET samplerate)
pkg_check_modules(XCB REQUIRED IMPORTED_TARGET xcb)  # the live view asks for the display first
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(PNG REQUIRED)

set(AVSA_MODELS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/models")

add_subdirectory(common)
add_subdirectory(robot)
add_subdirectory(sim)
add_subdirectory(perception/vision)
add_subdirectory(perception/audio)
add_subdirectory(attention)
add_subdirectory(drivers)
add_subdirectory(experiment)
add_subdirectory(tools)

if(AVSA_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(AVSA_BUILD_PYTHON)
  add_subdirectory(python)  # after enable_testing(): it registers the pytest suite
endif()
if(AVSA_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
