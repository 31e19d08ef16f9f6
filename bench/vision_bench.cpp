// The vision front end per RGB frame: our full cell model (3 channels, S scales, N
// orientations), our Gabor bank alone (FFT), the same Gabor bank with cv::filter2D (baseline;
// OpenCV switches to its DFT path for kernels this large), and cv::cornerHarris for reference,
// in the same run. Goal: full front end at 320x240 <= 12 ms, Gabor bank >= 10x filter2D.
//
//   build/release/bench/avsa_bench_vision
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "avsa/vision/cell_model.hpp"
#include "ratio_reporter.hpp"
#include "scene_image.hpp"

namespace {

void BM_CellModelFull(benchmark::State& state) {
  const cv::Mat img =
      avsa::bench::sceneImage(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  avsa::vision::CellModel model;
  model.process(img);  // plans and kernel spectra for this size
  for (auto _ : state) benchmark::DoNotOptimize(model.process(img).corners.data());
}

void BM_GaborBankFft(benchmark::State& state) {
  const cv::Mat img =
      avsa::bench::sceneImage(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  avsa::vision::CellModel model;
  (void)model.complexCells(img);
  for (auto _ : state) benchmark::DoNotOptimize(model.complexCells(img).size());
}

/// The same bank: for every channel and kernel, two real filter2D calls and a magnitude.
void BM_GaborBankFilter2D(benchmark::State& state) {
  const cv::Mat img =
      avsa::bench::sceneImage(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const avsa::vision::CellModelParameters p;
  std::vector<avsa::vision::GaborKernel> kernels;
  for (int j = 0; j < p.scales; ++j) {
    for (int i = 0; i < p.orientations; ++i)
      kernels.emplace_back(p.sigma(j), i * M_PI / p.orientations, p.intensity_scale);
  }
  for (auto _ : state) {
    const auto channels = avsa::vision::opponentChannels(img);
    for (const auto& ch : channels) {
      for (const auto& k : kernels) {
        cv::Mat re;
        cv::Mat im;
        cv::Mat mag;
        cv::filter2D(ch, re, CV_32F, k.real(), cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
        cv::filter2D(ch, im, CV_32F, k.imag(), cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
        cv::magnitude(re, im, mag);
        benchmark::DoNotOptimize(mag.data);
      }
    }
  }
}

void BM_CornerHarris(benchmark::State& state) {
  const cv::Mat img =
      avsa::bench::sceneImage(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  cv::Mat grey;
  cv::cvtColor(img, grey, cv::COLOR_RGB2GRAY);
  cv::Mat out;
  for (auto _ : state) {
    cv::cornerHarris(grey, out, 5, 3, 0.04);
    benchmark::DoNotOptimize(out.data);
  }
}

void sizes(benchmark::internal::Benchmark* b) {
  b->Args({320, 240})
      ->Args({640, 480})
      ->ArgNames({"w", "h"})
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
}

BENCHMARK(BM_CellModelFull)->Apply(sizes);
BENCHMARK(BM_GaborBankFft)->Apply(sizes);
BENCHMARK(BM_GaborBankFilter2D)->Apply(sizes);
BENCHMARK(BM_CornerHarris)->Apply(sizes);

}  // namespace

int main(int argc, char** argv) {
  return avsa::bench::runWithRatios(
      argc, argv,
      {{"BM_GaborBankFft", "BM_GaborBankFilter2D"}, {"BM_CellModelFull", "BM_CornerHarris"}});
}
