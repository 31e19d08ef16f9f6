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
                                                       AVSA_SCENARIOS_DIR="${CMAKE_SOURCE_DIR}/scenarios")
add_dependencies(avsa_scenario_tests avsa)
