// FFTW through avsa::fftw: buffers start zeroed, plans compute the transform, and plans made and
// destroyed from several threads at once stay correct (the planner's lock).
#include "avsa/common/fftw.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <thread>
#include <vector>

namespace avsa::fftw {
namespace {

/// |X[k]| of a real cosine on bin `bin` of an n-point transform: n / 2 there, 0 elsewhere.
void expectCosineSpectrum(int n, int bin, std::string* failure) {
  auto in = allocateFloat<float>(static_cast<std::size_t>(n));
  auto out = allocateFloat<std::complex<float>>(static_cast<std::size_t>(n / 2 + 1));
  const auto plan = planFloat("test", [&] {
    return fftwf_plan_dft_r2c_1d(n, in.get(), reinterpret_cast<fftwf_complex*>(out.get()),
                                 FFTW_ESTIMATE);
  });
  for (int i = 0; i < n; ++i) in.get()[i] = static_cast<float>(std::cos(2 * M_PI * bin * i / n));
  fftwf_execute(plan.get());
  for (int k = 0; k <= n / 2; ++k) {
    const double want = k == bin ? n / 2.0 : 0.0;
    if (std::abs(std::abs(out.get()[k]) - want) > 1e-3 * n) {
      *failure = "bin " + std::to_string(k) + ": " + std::to_string(std::abs(out.get()[k]));
      return;
    }
  }
}

TEST(Fftw, BuffersStartZeroed) {
  const auto b = allocateDouble<double>(1000);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(b.get()[i], 0.0);
  const auto c = allocateFloat<fftwf_complex>(513);
  for (int i = 0; i < 513; ++i) ASSERT_EQ(c.get()[i][0] + c.get()[i][1], 0.0f);
}

TEST(Fftw, ACosineLandsOnItsBinInSingleAndDoublePrecision) {
  std::string failure;
  expectCosineSpectrum(1024, 37, &failure);
  EXPECT_EQ(failure, "");
  auto spec = allocateDouble<fftw_complex>(257);
  auto time = allocateDouble<double>(512);
  spec.get()[5][0] = 1.0;  // bin 5 and its mirror image: 2 cos(2 pi 5 n / 512), unnormalised
  const auto plan = planDouble(
      "test", [&] { return fftw_plan_dft_c2r_1d(512, spec.get(), time.get(), FFTW_ESTIMATE); });
  fftw_execute(plan.get());
  for (int i = 0; i < 512; ++i)
    ASSERT_NEAR(time.get()[i], 2.0 * std::cos(2 * M_PI * 5 * i / 512), 1e-12);
}

TEST(Fftw, PlansMadeAndDestroyedOnManyThreadsAtOnceStayCorrect) {
  std::vector<std::string> failures(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([t, &failures] {
      for (int round = 0; round < 40 && failures[static_cast<std::size_t>(t)].empty(); ++round)
        expectCosineSpectrum(256 + 64 * t + round % 3 * 16, 3 + t, &failures[t]);
    });
  }
  for (auto& th : threads) th.join();
  for (const auto& f : failures) EXPECT_EQ(f, "");
}

}  // namespace
}  // namespace avsa::fftw
