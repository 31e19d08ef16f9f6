avsa_add_test(avsa_audio_tests
  SOURCES audition_test.cpp audition_sim_test.cpp fast_cosine_test.cpp hann_kernel_test.cpp
          spectral_floor_test.cpp direction_model_test.cpp noise_cancellation_test.cpp
          peaks_test.cpp stft_test.cpp pitch_grouping_test.cpp tracking_test.cpp
  LIBS avsa_audio avsa_sim)
target_include_directories(avsa_audio_tests PRIVATE ${CMAKE_SOURCE_DIR}/perception/audio/src)  # white-box: cosine, Hann kernel, floor
