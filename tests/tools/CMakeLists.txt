avsa_add_test(avsa_cli_tests
  SOURCES cli_test.cpp
  LIBS avsa_robot opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json)
target_compile_definitions(avsa_cli_tests PRIVATE AVSA_CLI="$<TARGET_FILE:avsa>")
add_dependencies(avsa_cli_tests avsa)
