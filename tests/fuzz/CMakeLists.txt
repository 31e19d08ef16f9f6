# Fuzz targets (docs/reliability.md): the readers of untrusted input. The targets build in every
# configuration and the normal suite replays the committed corpora through them; the `fuzz`
# preset (clang-14, AVSA_FUZZ=ON) builds libFuzzer executables instead, with bounded smoke runs.
add_library(avsa_fuzz_targets STATIC fuzz_targets.cpp)
target_link_libraries(avsa_fuzz_targets
  PUBLIC avsa_experiment avsa_attention avsa_vision avsa_sim avsa_drivers avsa_robot
  PRIVATE avsa_warnings)
target_include_directories(avsa_fuzz_targets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

set(AVSA_FUZZ_NAMES wav scenario knowledge object_model replay visca modbus sweep set midi)
set(AVSA_FUZZ_SECONDS 20 CACHE STRING "Seconds of each fuzz target's smoke run in CTest")
if(AVSA_FUZZ)
  foreach(name ${AVSA_FUZZ_NAMES})
    add_executable(fuzz_${name} libfuzzer_main.cpp)
    target_compile_definitions(fuzz_${name} PRIVATE AVSA_FUZZ_TARGET="${name}")
    target_link_libraries(fuzz_${name} PRIVATE avsa_fuzz_targets avsa_warnings)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    add_test(NAME Fuzz.${name}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/smoke.sh $<TARGET_FILE:fuzz_${name}>
                     ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
                     ${CMAKE_BINARY_DIR}/fuzz-artifacts/${name} ${AVSA_FUZZ_SECONDS})
    set_tests_properties(Fuzz.${name} PROPERTIES TIMEOUT 300)
  endforeach()
else()
  avsa_add_test(avsa_fuzz_replay_tests SOURCES replay_test.cpp LIBS avsa_fuzz_targets)
  target_compile_definitions(avsa_fuzz_replay_tests
    PRIVATE AVSA_FUZZ_CORPUS="${CMAKE_CURRENT_SOURCE_DIR}/corpus")
endif()
