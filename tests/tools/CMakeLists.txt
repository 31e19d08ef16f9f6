avsa_add_test(avsa_cli_tests
  SOURCES cli_test.cpp
  LIBS avsa_robot opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json)
target_compile_definitions(avsa_cli_tests PRIVATE AVSA_CLI="$<TARGET_FILE:avsa>")
add_dependencies(avsa_cli_tests avsa)

# The flute/violin scenario as a regression (a few minutes: it runs the closed loop six times).
avsa_add_test(avsa_scenario_tests
  SOURCES scenario_regression_test.cpp
  LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(avsa_scenario_tests PRIVATE AVSA_CLI="$<TARGET_FILE:avsa>"
                                                       AVSA_SCENARIOS_DIR="${CMAKE_SOURCE_DIR}/scenarios"
                                                   AVSA_MODELS_DIR="${CMAKE_SOURCE_DIR}/models")
add_dependencies(avsa_scenario_tests avsa)

# Sweeps: plans, the local executor (a killed job, a resume), the report in headless Chromium.
avsa_add_test(avsa_sweep_tests
  SOURCES sweep_test.cpp
  LIBS avsa_experiment opencv_imgcodecs nlohmann_json::nlohmann_json)
target_compile_definitions(avsa_sweep_tests PRIVATE AVSA_CLI="$<TARGET_FILE:avsa>"
                                                    AVSA_SCENARIOS_DIR="${CMAKE_SOURCE_DIR}/scenarios"
                                                   AVSA_MODELS_DIR="${CMAKE_SOURCE_DIR}/models")
add_dependencies(avsa_sweep_tests avsa)

# A real one-node SLURM cluster runs a sweep; skipped (exit 77, with the reason) without root.
add_test(NAME SweepSlurm.ArrayJobsGiveTheLocalExecutorsEvents
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_sweep_test.sh $<TARGET_FILE:avsa>
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/slurm_sweep.yaml)
set_tests_properties(SweepSlurm.ArrayJobsGiveTheLocalExecutorsEvents PROPERTIES
                     SKIP_RETURN_CODE 77 TIMEOUT 300 ENVIRONMENT_MODIFICATION "DISPLAY=unset:")

# The scenario suite through the sweep's local executor: every job passes (a fresh directory
# each time, so that no earlier build's results are resumed): the suite's scenarios, then the
# flute/violin scenario's seeds 1 to 10.
add_test(NAME ScenarioSuite.EveryJobPasses
         COMMAND bash -c "rm -rf \"$1\" \"$1-seeds\" && \"$0\" sweep run \"$2\" --out \"$1\" --executor local && \"$0\" sweep report \"$1\" && \"$0\" sweep run \"$3\" --out \"$1-seeds\" --executor local && \"$0\" sweep report \"$1-seeds\""
                 $<TARGET_FILE:avsa> ${CMAKE_BINARY_DIR}/scenario-suite ${CMAKE_SOURCE_DIR}/scenarios/suite.sweep.yaml
                 ${CMAKE_SOURCE_DIR}/scenarios/suite_seeds.sweep.yaml)
set_tests_properties(ScenarioSuite.EveryJobPasses PROPERTIES
                     TIMEOUT 1500 ENVIRONMENT_MODIFICATION "DISPLAY=unset:")
# The flute/violin scenario in every processing mode (event and every frame, 320 x 240 and
# 640 x 480, 5 to 30 Hz): the same foci in each.
add_test(NAME ScenarioSuite.EveryProcessingModePasses
         COMMAND bash -c "rm -rf \"$1\" && \"$0\" sweep run \"$2\" --out \"$1\" --executor local && \"$0\" sweep report \"$1\""
                 $<TARGET_FILE:avsa> ${CMAKE_BINARY_DIR}/scenario-modes ${CMAKE_SOURCE_DIR}/scenarios/modes.sweep.yaml)
set_tests_properties(ScenarioSuite.EveryProcessingModePasses PROPERTIES
                     TIMEOUT 1500 ENVIRONMENT_MODIFICATION "DISPLAY=unset:")

# Hostile input end to end: bad files exit 1 naming file and field, never 3.
avsa_add_test(avsa_bad_input_tests
  SOURCES bad_input_test.cpp
  LIBS opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json)
target_compile_definitions(avsa_bad_input_tests PRIVATE AVSA_CLI="$<TARGET_FILE:avsa>"
                                                        AVSA_SCENARIOS_DIR="${CMAKE_SOURCE_DIR}/scenarios"
                                                   AVSA_MODELS_DIR="${CMAKE_SOURCE_DIR}/models")
add_dependencies(avsa_bad_input_tests avsa)

# Values checked where they are written (#36): exit 1, one line, no output, no work done.
avsa_add_test(avsa_checked_input_tests SOURCES checked_input_test.cpp LIBS avsa_sim)
target_compile_definitions(avsa_checked_input_tests PRIVATE AVSA_CLI="$<TARGET_FILE:avsa>"
                                                           AVSA_SCENARIOS_DIR="${CMAKE_SOURCE_DIR}/scenarios"
                                                           AVSA_MODELS_DIR="${CMAKE_SOURCE_DIR}/models")
add_dependencies(avsa_checked_input_tests avsa)

# avsa run killed at random instants over an existing output (54 kills, three signals).
avsa_add_test(avsa_kill_tests
  SOURCES kill_test.cpp
  LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(avsa_kill_tests PRIVATE AVSA_CLI="$<TARGET_FILE:avsa>"
                                                   AVSA_SCENARIOS_DIR="${CMAKE_SOURCE_DIR}/scenarios"
                                                   AVSA_MODELS_DIR="${CMAKE_SOURCE_DIR}/models")
add_dependencies(avsa_kill_tests avsa)

# The scenario language end to end: sound truth, expectations, triggers, bare file names.
avsa_add_test(avsa_scenario_language_tests
  SOURCES scenario_language_test.cpp
  LIBS avsa_sim nlohmann_json::nlohmann_json)
target_compile_definitions(avsa_scenario_language_tests PRIVATE AVSA_CLI="$<TARGET_FILE:avsa>"
                                                    AVSA_SCENARIOS_DIR="${CMAKE_SOURCE_DIR}/scenarios")
add_dependencies(avsa_scenario_language_tests avsa)

# The live view under a virtual X display (Xvfb started and stopped by the test, by its pid):
# the window shows the run's view.png pixel for pixel; without a display, --view is refused.
avsa_add_test(avsa_live_view_tests
  SOURCES live_view_test.cpp
  LIBS opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json)
target_compile_definitions(avsa_live_view_tests PRIVATE AVSA_CLI="$<TARGET_FILE:avsa>"
                                                        AVSA_SCENARIOS_DIR="${CMAKE_SOURCE_DIR}/scenarios")
add_dependencies(avsa_live_view_tests avsa)
