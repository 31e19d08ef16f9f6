avsa_add_test(avsa_audio_tests
  SOURCES audition_test.cpp audition_sim_test.cpp
  LIBS avsa_audio avsa_sim)
