#pragma once
// AVSA_ROW_LOOP marks a hot row loop: kept out of line (so that its restrict-qualified loops
// vectorise) and, with GCC on x86-64, compiled for AVX2 and for the baseline, chosen at load
// time (function multiversioning). Other compilers (clang for the fuzz preset) get one version.
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
#define AVSA_ROW_LOOP [[gnu::noinline, gnu::target_clones("avx2", "default")]]
#else
#define AVSA_ROW_LOOP [[gnu::noinline]]
#endif
