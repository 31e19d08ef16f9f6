// Our inexact subgraph matcher against boost::vf2_subgraph_mono on the same exact problems
// (random image graphs, a 4-cycle model, every mapping enumerated), and ours with one tolerated
// missing edge. Goal: no slower than VF2 exact, no more than 10x slower with a missing edge.
// Like VF2's, our streaming search (forEachMatch) hands each mapping to a callback that counts
// it; findAll also stores every match (one allocation per match), reported alongside.
// Before them, on a 320x240 scene (bench/scene_image.hpp): graph extraction from the cell
// model's maps (Sect. 5), and recognition of the scenario's violin (square) and flute
// (triangle) models in it as the attention system does it (corner polygons, then findCopies);
// and graph extraction on a real photograph (Debian's matplotlib-data ships grace_hopper.jpg)
// at 320x240 and 640x480, where textured regions give hundreds of contours.
//
//   build/release/bench/avsa_bench_matching
#include <benchmark/benchmark.h>

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/vf2_sub_graph_iso.hpp>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "avsa/vision/cell_model.hpp"
#include "avsa/vision/graph_extraction.hpp"
#include "avsa/vision/graph_matching.hpp"
#include "ratio_reporter.hpp"
#include "scene_image.hpp"

namespace {

using avsa::vision::AttributedGraph;
using BoostGraph = boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS>;

struct Problem {
  AttributedGraph image;
  AttributedGraph model;
  BoostGraph large;
  BoostGraph small;
};

Problem problem(int n) {
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> coord(0.0, 640.0);
  std::bernoulli_distribution edge(3.0 / n);
  Problem p;
  std::vector<cv::Point2d> pts;
  std::vector<std::pair<int, int>> edges;
  for (int i = 0; i < n; ++i) pts.emplace_back(coord(gen), coord(gen));
  p.large = BoostGraph(static_cast<std::size_t>(n));
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      if (edge(gen)) {
        edges.emplace_back(a, b);
        boost::add_edge(static_cast<std::size_t>(a), static_cast<std::size_t>(b), p.large);
      }
    }
  }
  p.image = AttributedGraph::fromPolygonEdges(pts, edges);
  const std::vector<std::pair<int, int>> cycle = {{0, 1}, {1, 2}, {2, 3}, {3, 0}};
  p.model = AttributedGraph::fromPolygonEdges({{0, 0}, {10, 0}, {10, 10}, {0, 10}}, cycle);
  p.small = BoostGraph(4);
  for (const auto& [a, b] : cycle)
    boost::add_edge(static_cast<std::size_t>(a), static_cast<std::size_t>(b), p.small);
  return p;
}

avsa::vision::MatchTolerances structural(double missing) {
  avsa::vision::MatchTolerances t;
  t.angle_deg = t.average_angle_deg = 360.0;
  t.ratio = t.average_ratio = 1e12;
  t.max_missing_cost = missing;
  return t;
}

void BM_GraphExtraction(benchmark::State& state) {
  avsa::vision::CellModel cells;
  const auto maps = cells.process(avsa::bench::sceneImage(320, 240));
  std::size_t vertices = 0;
  std::size_t edges = 0;
  for (auto _ : state) {
    const auto g = avsa::vision::extractGraph(maps, cells.parameters());
    vertices = g.graph.vertices.size();
    edges = g.graph.edges.size();
    benchmark::DoNotOptimize(vertices);
  }
  state.counters["vertices"] = static_cast<double>(vertices);
  state.counters["edges"] = static_cast<double>(edges);
}

void BM_GraphExtractionPhotograph(benchmark::State& state) {
  const std::filesystem::path photo = "/usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg";
  cv::Mat bgr = cv::imread(photo.string());
  if (bgr.empty()) {
    state.SkipWithError("no /usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg");
    return;
  }
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  cv::resize(rgb, rgb, cv::Size(static_cast<int>(state.range(0)), static_cast<int>(state.range(1))),
             0, 0, cv::INTER_AREA);
  avsa::vision::CellModel cells;
  const auto maps = cells.process(rgb);
  std::size_t contours = 0;
  for (auto _ : state) {
    const auto g = avsa::vision::extractGraph(maps, cells.parameters());
    contours = g.contours.size();
    benchmark::DoNotOptimize(contours);
  }
  state.counters["corners"] = static_cast<double>(maps.corners.size());
  state.counters["contours"] = static_cast<double>(contours);
}

/// The scenario's shape models (scenarios/flute_violin.knowledge.yaml).
const AttributedGraph kViolinSquare = AttributedGraph::fromPolygonEdges(
    {{0, 0}, {14, 0}, {14, 14}, {0, 14}}, {{0, 1}, {1, 2}, {2, 3}, {3, 0}});
const AttributedGraph kFluteTriangle =
    AttributedGraph::fromPolygonEdges({{0, 0}, {10, 0}, {5, 8.66}}, {{0, 1}, {1, 2}, {2, 0}});

void BM_FluteViolinModelsInScene(benchmark::State& state) {
  avsa::vision::CellModel cells;
  const auto maps = cells.process(avsa::bench::sceneImage(320, 240));
  const auto scene = avsa::vision::extractGraph(maps, cells.parameters());
  const avsa::vision::GraphMatcher violin(kViolinSquare, {});
  const avsa::vision::GraphMatcher flute(kFluteTriangle, {});
  std::size_t squares = 0;
  std::size_t triangles = 0;
  for (auto _ : state) {
    squares = triangles = 0;
    for (const auto& corners : avsa::vision::cornerPolygons(scene.graph)) {
      std::vector<std::pair<int, int>> ring;
      for (std::size_t i = 0; i < corners.size(); ++i)
        ring.emplace_back(static_cast<int>(i), static_cast<int>((i + 1) % corners.size()));
      const auto polygon = AttributedGraph::fromPolygonEdges(corners, ring);
      squares += violin.findCopies(polygon).size();
      triangles += flute.findCopies(polygon).size();
    }
    benchmark::DoNotOptimize(squares + triangles);
  }
  state.counters["violins"] = static_cast<double>(squares);
  state.counters["flutes"] = static_cast<double>(triangles);
}

BENCHMARK(BM_GraphExtraction)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GraphExtractionPhotograph)
    ->Args({320, 240})
    ->Args({640, 480})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_FluteViolinModelsInScene)->Unit(benchmark::kMicrosecond);

void BM_OurMatcherExact(benchmark::State& state) {
  const Problem p = problem(static_cast<int>(state.range(0)));
  const avsa::vision::GraphMatcher m(p.model, structural(0.0));
  for (auto _ : state) benchmark::DoNotOptimize(m.findAll(p.image).size());
}

void BM_BoostVf2Exact(benchmark::State& state) {
  const Problem p = problem(static_cast<int>(state.range(0)));
  std::size_t count = 0;
  for (auto _ : state) {
    count = 0;
    boost::vf2_subgraph_mono(p.small, p.large, [&](const auto&, const auto&) {
      ++count;
      return true;
    });
    benchmark::DoNotOptimize(count);
  }
  state.counters["matches"] = static_cast<double>(count);
}

void BM_OurMatcherOneMissingEdge(benchmark::State& state) {
  const Problem p = problem(static_cast<int>(state.range(0)));
  const avsa::vision::GraphMatcher m(p.model, structural(1.0));
  std::size_t matches = 0;
  for (auto _ : state) benchmark::DoNotOptimize(matches = m.findAll(p.image).size());
  state.counters["matches"] = static_cast<double>(matches);  // VF2's exact problem has far fewer
}

/// Our streaming search with a counting callback, as VF2 is timed.
void runStreaming(benchmark::State& state, double missing) {
  const Problem p = problem(static_cast<int>(state.range(0)));
  const avsa::vision::GraphMatcher m(p.model, structural(missing));
  std::size_t count = 0;
  for (auto _ : state) {
    count = 0;
    m.forEachMatch(p.image, [&](const avsa::vision::GraphMatch&) { return ++count, true; });
    benchmark::DoNotOptimize(count);
  }
  state.counters["matches"] = static_cast<double>(count);
}
void BM_OurStreamingExact(benchmark::State& state) {
  runStreaming(state, 0.0);
}
void BM_OurStreamingOneMissingEdge(benchmark::State& state) {
  runStreaming(state, 1.0);
}
BENCHMARK(BM_OurStreamingExact)->Arg(30)->Arg(60)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_OurStreamingOneMissingEdge)->Arg(30)->Arg(60)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_OurMatcherExact)->Arg(30)->Arg(60)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BoostVf2Exact)->Arg(30)->Arg(60)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_OurMatcherOneMissingEdge)->Arg(30)->Arg(60)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  return avsa::bench::runWithRatios(argc, argv,
                                    {{"BM_OurStreamingExact", "BM_BoostVf2Exact"},
                                     {"BM_OurStreamingOneMissingEdge", "BM_BoostVf2Exact"},
                                     {"BM_OurMatcherExact", "BM_BoostVf2Exact"},
                                     {"BM_OurMatcherOneMissingEdge", "BM_BoostVf2Exact"}});
}
