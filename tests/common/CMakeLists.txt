avsa_add_test(avsa_common_tests
  SOURCES atomic_file_test.cpp yaml_reader_test.cpp fftw_test.cpp progress_test.cpp
  LIBS avsa_common)
