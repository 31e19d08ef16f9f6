#pragma once
// A console reporter that, after the usual table, prints each benchmark's wall time as a ratio
// to a baseline benchmark with the same arguments measured in the same run:
//   ratio BM_Ours/w:320/h:240 vs BM_Baseline: 0.97 (ours 1.60 ms, baseline 1.65 ms)
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace avsa::bench {

class RatioReporter : public benchmark::ConsoleReporter {
 public:
  /// Pairs of (candidate, baseline) benchmark function names, e.g. {"BM_Ours", "BM_Baseline"}.
  explicit RatioReporter(std::vector<std::pair<std::string, std::string>> pairs)
      : pairs_(std::move(pairs)) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& run : runs) {
      if (run.run_type != Run::RT_Iteration || run.iterations == 0) continue;
      seconds_[run.benchmark_name()] =
          run.real_accumulated_time / static_cast<double>(run.iterations);
    }
    ConsoleReporter::ReportRuns(runs);
  }

  void Finalize() override {
    ConsoleReporter::Finalize();
    for (const auto& [name, seconds] : seconds_) {
      for (const auto& [ours, base] : pairs_) {
        if (name.rfind(ours + "/", 0) != 0) continue;
        const std::string args = name.substr(ours.size());
        const auto it = seconds_.find(base + args);
        if (it == seconds_.end()) continue;
        std::printf("ratio %s vs %s: %.3f (ours %.3f ms, baseline %.3f ms per iteration)\n",
                    name.c_str(), base.c_str(), seconds / it->second, 1e3 * seconds,
                    1e3 * it->second);
      }
    }
  }

 private:
  std::vector<std::pair<std::string, std::string>> pairs_;
  std::map<std::string, double> seconds_;
};

/// main() for a benchmark program whose figures are ratios against baselines.
inline int runWithRatios(int argc, char** argv,
                         std::vector<std::pair<std::string, std::string>> pairs) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter(std::move(pairs));
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}

}  // namespace avsa::bench
