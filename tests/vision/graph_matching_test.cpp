#include "avsa/vision/graph_matching.hpp"

#include <gtest/gtest.h>

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/vf2_sub_graph_iso.hpp>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>

namespace avsa::vision {
namespace {

std::vector<std::pair<int, int>> ring(int n, int offset = 0) {
  std::vector<std::pair<int, int>> e;
  for (int i = 0; i < n; ++i) e.emplace_back(offset + i, offset + (i + 1) % n);
  return e;
}

std::vector<cv::Point2d> regular(int n, double r, cv::Point2d c, double rot) {
  std::vector<cv::Point2d> p;
  for (int i = 0; i < n; ++i)
    p.push_back(
        c + r * cv::Point2d(std::cos(rot + 2 * M_PI * i / n), std::sin(rot + 2 * M_PI * i / n)));
  return p;
}

/// Several polygons in one image graph.
AttributedGraph scene(const std::vector<std::vector<cv::Point2d>>& polys) {
  std::vector<cv::Point2d> pts;
  std::vector<std::pair<int, int>> edges;
  for (const auto& p : polys) {
    const auto e = ring(static_cast<int>(p.size()), static_cast<int>(pts.size()));
    edges.insert(edges.end(), e.begin(), e.end());
    pts.insert(pts.end(), p.begin(), p.end());
  }
  return AttributedGraph::fromPolygonEdges(pts, edges);
}

const AttributedGraph kTriangle =
    AttributedGraph::fromPolygonEdges(regular(3, 10, {0, 0}, 0), ring(3));
const AttributedGraph kSquare =
    AttributedGraph::fromPolygonEdges(regular(4, 10, {0, 0}, 0), ring(4));

/// n random vertices in a 500 px square, each pair joined with probability p.
AttributedGraph randomGraph(std::mt19937& gen, int n, double p) {
  std::uniform_real_distribution<double> coord(0.0, 500.0);
  std::bernoulli_distribution edge(p);
  std::vector<cv::Point2d> pts;
  for (int i = 0; i < n; ++i) pts.emplace_back(coord(gen), coord(gen));
  std::vector<std::pair<int, int>> edges;
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      if (edge(gen)) edges.emplace_back(a, b);
    }
  }
  return AttributedGraph::fromPolygonEdges(pts, edges);
}

/// No attribute pruning: pure structure, with a budget for missing edges.
MatchTolerances structural(double max_missing_cost) {
  MatchTolerances t;
  t.angle_deg = t.average_angle_deg = 360.0;
  t.ratio = t.average_ratio = 1e12;
  t.max_missing_cost = max_missing_cost;
  return t;
}

TEST(GraphMatcher, FindsEveryCopyTwoTrianglesAndARectangle) {
  // Translated, rotated and scaled copies: the attributes are invariant to all three.
  const auto image = scene({regular(3, 30, {100, 100}, 0.3), regular(3, 55, {300, 120}, 2.0),
                            regular(4, 40, {200, 300}, 0.7)});
  MatchTolerances tol;
  const GraphMatcher tri(kTriangle, tol);
  const GraphMatcher sq(kSquare, tol);
  EXPECT_EQ(tri.findCopies(image).size(), 2u);
  EXPECT_EQ(tri.findAll(image).size(), 2u * 6u);  // each triangle in its 6 automorphic mappings
  EXPECT_EQ(sq.findCopies(image).size(), 1u);
  EXPECT_EQ(sq.findAll(image).size(), 8u);
}

TEST(GraphMatcher, APentagonAndALongThinRectangleAreNotTrianglesOrSquares) {
  const auto pentagon = regular(5, 40, {100, 100}, 0.2);
  const std::vector<cv::Point2d> thin = {{300, 300}, {400, 300}, {400, 320}, {300, 320}};  // 5 : 1
  const auto image = scene({pentagon, thin});
  MatchTolerances tol;
  EXPECT_TRUE(GraphMatcher(kTriangle, tol).findCopies(image).empty());
  EXPECT_TRUE(GraphMatcher(kSquare, tol).findCopies(image).empty());
}

TEST(GraphMatcher, AMissingContourIsToleratedAtItsEdgeCost) {
  // The image square lacks one side.
  auto pts = regular(4, 40, {200, 200}, 0.4);
  const auto image = AttributedGraph::fromPolygonEdges(pts, {{0, 1}, {1, 2}, {2, 3}});
  MatchTolerances strict;
  EXPECT_TRUE(GraphMatcher(kSquare, strict).findCopies(image).empty());
  MatchTolerances tolerant;
  tolerant.max_missing_cost = 1.0;
  const auto m = GraphMatcher(kSquare, tolerant, {0.5, 1.0, 1.0, 0.8}).findCopies(image);
  ASSERT_EQ(m.size(), 1u);
  // The best mapping leaves out the model edge whose EC is lowest.
  EXPECT_DOUBLE_EQ(m[0].cost, 0.5);
}

TEST(GraphMatcher, TolerancesTighterThanTheNoiseReject) {
  std::mt19937 gen(4);
  std::normal_distribution<double> noise(0.0, 1.5);
  auto pts = regular(4, 40, {200, 200}, 0.4);
  for (auto& p : pts) p += cv::Point2d(noise(gen), noise(gen));
  const auto image = AttributedGraph::fromPolygonEdges(pts, ring(4));
  MatchTolerances loose;
  const auto found = GraphMatcher(kSquare, loose).findCopies(image);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_GT(found[0].max_angle_diff_deg, 0.5);  // the noise bends the angles by a few degrees
  MatchTolerances tight = loose;
  tight.angle_deg = 0.5 * found[0].max_angle_diff_deg;
  EXPECT_TRUE(GraphMatcher(kSquare, tight).findCopies(image).empty());
  MatchTolerances tight_ratio = loose;
  tight_ratio.ratio = 1.0 + 0.5 * (found[0].max_ratio_diff - 1.0);
  EXPECT_TRUE(GraphMatcher(kSquare, tight_ratio).findCopies(image).empty());
}

using BoostGraph = boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS>;

TEST(GraphMatcher, ExactProblemsGiveTheSameMatchesAsBoostVf2) {
  std::mt19937 gen(11);
  const MatchTolerances open = structural(0.0);
  int compared = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 9;
    const auto image = randomGraph(gen, n, 0.3);
    // The model: a path or star of 4 vertices.
    const std::vector<cv::Point2d> mp = {{0, 0}, {10, 0}, {20, 5}, {5, 15}};
    const std::vector<std::pair<int, int>> me =
        trial % 2 == 0 ? std::vector<std::pair<int, int>>{{0, 1}, {1, 2}, {2, 3}}
                       : std::vector<std::pair<int, int>>{{0, 1}, {0, 2}, {0, 3}};
    const auto model = AttributedGraph::fromPolygonEdges(mp, me);
    std::set<std::vector<int>> ours;
    for (const auto& m : GraphMatcher(model, open).findAll(image)) ours.insert(m.mapping);
    BoostGraph small(4);
    BoostGraph large(static_cast<std::size_t>(n));
    for (const auto& [a, b] : me)
      boost::add_edge(static_cast<std::size_t>(a), static_cast<std::size_t>(b), small);
    for (const auto& e : image.edges)
      boost::add_edge(static_cast<std::size_t>(e.a), static_cast<std::size_t>(e.b), large);
    std::set<std::vector<int>> theirs;
    const auto callback = [&](const auto& f, const auto&) {
      std::vector<int> m(4);
      for (std::size_t v = 0; v < 4; ++v) m[v] = static_cast<int>(boost::get(f, v));
      theirs.insert(m);
      return true;
    };
    boost::vf2_subgraph_mono(small, large, callback);
    EXPECT_EQ(ours, theirs) << "trial " << trial;
    compared += static_cast<int>(theirs.size());
  }
  EXPECT_GT(compared, 100);  // the comparison compared many matches
}

TEST(GraphMatcher, StreamingVisitsWhatFindAllReturnsAgreesWithBruteForceAndStops) {
  // A random graph of 9 vertices and a square with one tolerated missing side: a mapping
  // matches when the model edges it lacks cost at most the budget. Brute force over all
  // 9 * 8 * 7 * 6 injective maps is the independent count.
  std::mt19937 gen(5);
  const int n = 9;
  const auto image = randomGraph(gen, n, 0.4);
  const GraphMatcher matcher(kSquare, structural(1.0));
  std::set<std::vector<int>> brute;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      for (int c = 0; c < n; ++c)
        for (int d = 0; d < n; ++d) {
          const std::vector<int> m = {a, b, c, d};
          if (std::set<int>(m.begin(), m.end()).size() < 4) continue;
          int absent = 0;
          for (const auto& e : kSquare.edges) {
            absent += image.edgeBetween(m[static_cast<std::size_t>(e.a)],
                                        m[static_cast<std::size_t>(e.b)]) < 0;
          }
          if (absent <= 1) brute.insert(m);
        }
  std::vector<GraphMatch> streamed;
  matcher.forEachMatch(image, [&](const GraphMatch& m) {
    streamed.push_back(m);
    return true;
  });
  const auto all = matcher.findAll(image);
  ASSERT_EQ(streamed.size(), all.size());
  std::set<std::vector<int>> found;
  for (std::size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(streamed[i].mapping, all[i].mapping);
    EXPECT_EQ(streamed[i].cost, all[i].cost);
    found.insert(all[i].mapping);
  }
  std::printf("square, one side tolerated: %zu matches, brute force %zu\n", all.size(),
              brute.size());
  EXPECT_EQ(found.size(), all.size());  // each mapping once
  EXPECT_EQ(found, brute);
  ASSERT_GT(all.size(), 20u);
  // Stopping: the search ends at the visit that returns false.
  int visits = 0;
  matcher.forEachMatch(image, [&](const GraphMatch&) { return ++visits < 7; });
  EXPECT_EQ(visits, 7);
}

}  // namespace
}  // namespace avsa::vision
