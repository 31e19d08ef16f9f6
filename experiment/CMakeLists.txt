# The experiment layer (docs/architecture.md): everything the two front ends (the avsa CLI in
# tools/ and the Python module in python/) do with the libraries below, written once: building
# and running the loop of a scenario on a backend, its recorder and report, the environment,
# the analyses of a recording, an image or a stereo pair, rendering and audio simulation of a
# scene, sweeps, staged outputs and plots. No CLI11 here: tools/ is the command line's glue.
add_library(avsa_experiment
  src/audio_simulation.cpp
  src/cognition.cpp
  src/environment.cpp
  src/event_log.cpp
  src/image_analysis.cpp
  src/live_view.cpp
  src/loop_view.cpp
  src/parse.cpp
  src/plots.cpp
  src/png.cpp
  src/recorder.cpp
  src/render.cpp
  src/run.cpp
  src/run_checks.cpp
  src/run_metrics.cpp
  src/run_figures.cpp
  src/run_writers.cpp
  src/session.cpp
  src/staged_output.cpp
  src/sweep_exec.cpp
  src/sweep_plan.cpp
  src/sweep_report.cpp
  src/view_composer.cpp
  src/wav_analysis.cpp
)
add_library(avsa::experiment ALIAS avsa_experiment)
target_include_directories(avsa_experiment PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(avsa_experiment
  PUBLIC avsa_attention avsa_audio avsa_vision avsa_sim avsa_robot avsa_common
         nlohmann_json::nlohmann_json opencv_core
  PRIVATE avsa_warnings opencv_highgui opencv_imgcodecs opencv_imgproc opencv_videoio spdlog::spdlog
          PNG::PNG PkgConfig::XCB)
if(AVSA_HAVE_DRIVERS)
  target_link_libraries(avsa_experiment PUBLIC avsa_drivers)
  target_compile_definitions(avsa_experiment PRIVATE AVSA_HAVE_DRIVERS)
endif()
