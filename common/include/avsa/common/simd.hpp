#pragma once
// Function multiversioning for hot loops. With GCC on x86-64 a marked function is compiled for
// AVX2 and for the x86-64 baseline, and the version is chosen at load time; other compilers
// (clang for the fuzz preset) get one version.
//
// AVSA_TARGET_CLONES: the two versions; the inline helpers the function calls are compiled into
// each of them.
// AVSA_ROW_LOOP: a hot row loop, also kept out of line so that its restrict-qualified loops
// vectorise.
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
#define AVSA_TARGET_CLONES __attribute__((target_clones("avx2", "default")))
#define AVSA_ROW_LOOP [[gnu::noinline, gnu::target_clones("avx2", "default")]]
#else
#define AVSA_TARGET_CLONES
#define AVSA_ROW_LOOP [[gnu::noinline]]
#endif
