# Google Benchmark programs. Each prints its figure next to a baseline measured in the same run.
add_executable(avsa_bench_render render_bench.cpp)
target_link_libraries(avsa_bench_render PRIVATE avsa_sim mujoco::mujoco PkgConfig::OSMESA
                                                benchmark::benchmark avsa_warnings)
target_compile_definitions(avsa_bench_render PRIVATE AVSA_MODELS_DIR="${AVSA_MODELS_DIR}")

add_executable(avsa_bench_acoustics acoustics_bench.cpp)
target_link_libraries(avsa_bench_acoustics PRIVATE avsa_sim benchmark::benchmark avsa_warnings)
target_compile_definitions(avsa_bench_acoustics PRIVATE AVSA_MODELS_DIR="${AVSA_MODELS_DIR}")

add_executable(avsa_bench_vision vision_bench.cpp)
target_link_libraries(avsa_bench_vision PRIVATE avsa_vision avsa_sim opencv_imgproc opencv_imgcodecs
                                                opencv_features2d benchmark::benchmark avsa_warnings)
target_compile_definitions(avsa_bench_vision PRIVATE AVSA_MODELS_DIR="${AVSA_MODELS_DIR}")

add_executable(avsa_bench_audition audition_bench.cpp)
target_link_libraries(avsa_bench_audition PRIVATE avsa_audio avsa_sim benchmark::benchmark avsa_warnings)
target_compile_definitions(avsa_bench_audition PRIVATE AVSA_MODELS_DIR="${AVSA_MODELS_DIR}"
                                                       AVSA_CLI="$<TARGET_FILE:avsa>")
add_dependencies(avsa_bench_audition avsa)

add_executable(avsa_bench_matching matching_bench.cpp)
target_link_libraries(avsa_bench_matching PRIVATE avsa_vision opencv_imgproc opencv_imgcodecs benchmark::benchmark
                                          avsa_warnings)
