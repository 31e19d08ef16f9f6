#include "avsa/vision/graph_extraction.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "../support/photograph.hpp"
#include "synthetic.hpp"

namespace avsa::vision {
namespace {

int nearestVertex(const AttributedGraph& g, const cv::Point2d& p, double* dist) {
  int best = -1;
  *dist = 1e300;
  for (std::size_t i = 0; i < g.vertices.size(); ++i) {
    const double d = std::hypot(g.vertices[i].position.x - p.x, g.vertices[i].position.y - p.y);
    if (d < *dist) {
      *dist = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

TEST(GraphExtraction, PolygonsGiveTheirCornersAndSidesAtAnyRotationAndScale) {
  CellModel model;
  int images = 0;
  for (const auto& [name, shape] :
       {std::pair<std::string, testing::Shape>{"triangle", testing::triangle(80)},
        {"rectangle", testing::rectangle(80, 55)}}) {
    for (const double scale : {0.5, 1.0, 2.0}) {
      for (double angle = 10; angle < 360; angle += 45) {
        const int side = static_cast<int>(std::ceil(120 * scale)) + 60;
        const auto s =
            testing::transformed(shape, angle, scale, {side / 2.0 + 0.3, side / 2.0 - 0.2});
        cv::Mat img =
            testing::render({side, side}, {s}, cv::Scalar(30, 30, 30), cv::Scalar(190, 190, 190));
        testing::addNoise(img, 2.0, static_cast<unsigned>(images + 1));  // mild sensor noise
        const auto cells = model.process(img);
        const auto g = extractGraph(cells, model.parameters());
        SCOPED_TRACE(name + " scale " + std::to_string(scale) + " angle " + std::to_string(angle));
        ASSERT_EQ(g.graph.vertices.size(), s.corners.size());
        ASSERT_EQ(g.graph.edges.size(), s.corners.size());
        std::vector<int> id;
        for (const auto& c : s.corners) {
          double d = 0.0;
          id.push_back(nearestVertex(g.graph, c, &d));
          EXPECT_LE(d, 2.0);
        }
        for (std::size_t i = 0; i < id.size(); ++i) {
          EXPECT_GE(g.graph.edgeBetween(id[i], id[(i + 1) % id.size()]), 0) << "side " << i;
        }
        // Contours without gaps: every chain is 8-connected from vertex to vertex.
        for (const auto& c : g.contours) {
          for (std::size_t k = 1; k < c.pixels.size(); ++k) {
            EXPECT_LE(std::max(std::abs(c.pixels[k].x - c.pixels[k - 1].x),
                               std::abs(c.pixels[k].y - c.pixels[k - 1].y)),
                      1);
          }
          EXPECT_EQ(c.freeman.size() + 1, c.pixels.size());
        }
        ++images;
      }
    }
  }
  EXPECT_EQ(images, 2 * 3 * 8);
}

TEST(GraphExtraction, AnImageOfTwoTrianglesAndARectangleMatchesEachModelEveryTime) {
  const auto t1 = testing::transformed(testing::triangle(60), 15, 1.0, {80.3, 90.1});
  const auto t2 = testing::transformed(testing::triangle(60), 200, 1.4, {250.2, 110.4});
  const auto r1 = testing::transformed(testing::rectangle(70, 70), 30, 1.0, {170.1, 230.3});
  const auto pent =
      testing::transformed(testing::polygon({{0, -40}, {38, -12}, {24, 32}, {-24, 32}, {-38, -12}}),
                           5, 1.0, {320.0, 250.0});
  cv::Mat img = testing::render({400, 320}, {t1, t2, r1, pent}, cv::Scalar(30, 30, 30),
                                cv::Scalar(190, 190, 190));
  testing::addNoise(img, 2.0, 9);
  CellModel model;
  const auto cells = model.process(img);
  const auto g = extractGraph(cells, model.parameters());
  const auto tri =
      AttributedGraph::fromPolygonEdges({{0, 0}, {10, 0}, {5, 8.66}}, {{0, 1}, {1, 2}, {2, 0}});
  const auto sq = AttributedGraph::fromPolygonEdges({{0, 0}, {10, 0}, {10, 10}, {0, 10}},
                                                    {{0, 1}, {1, 2}, {2, 3}, {3, 0}});
  EXPECT_EQ(GraphMatcher(tri, {}).findCopies(g.graph).size(), 2u);
  EXPECT_EQ(GraphMatcher(sq, {}).findCopies(g.graph).size(), 1u);
}

TEST(GraphExtraction, APGivesItsCornersOneBowlContourAndAClosedCounterAsInFig6) {
  // Fig. 3a / 6: the P's line-end and junction corners, the bowl's contour from the stalk's top
  // round to the junction, and the round counter as one closed chain on one edge maximum.
  CellModel model;
  int images = 0;
  for (const double scale : {1.0, 1.1}) {
    for (double angle = 5; angle < 360; angle += 30) {
      const auto s = testing::transformed(testing::pRound(), angle, scale, {210.3, 210.2});
      cv::Mat img =
          testing::render({420, 420}, {s}, cv::Scalar(30, 30, 30), cv::Scalar(190, 190, 190));
      testing::addNoise(img, 2.0, static_cast<unsigned>(images + 11));
      const auto g = extractGraph(model.process(img), model.parameters());
      SCOPED_TRACE("scale " + std::to_string(scale) + " angle " + std::to_string(angle));
      ASSERT_EQ(g.graph.vertices.size(), 5u);  // four corners and the counter's edge maximum
      ASSERT_EQ(g.graph.edges.size(), 5u);
      std::vector<int> id;
      for (const auto& c : s.corners) {
        double d = 0.0;
        id.push_back(nearestVertex(g.graph, c, &d));
        EXPECT_LE(d, 2.0);
        EXPECT_EQ(g.graph.vertices[static_cast<std::size_t>(id.back())].type, 0);
      }
      for (std::size_t i = 0; i < id.size(); ++i)
        EXPECT_GE(g.graph.edgeBetween(id[i], id[(i + 1) % id.size()]), 0) << "side " << i;
      // The bowl: top run, half circle, bottom run (d + pi r + d, scaled).
      const int bowl = g.graph.edgeBetween(id[3], id[0]);
      ASSERT_GE(bowl, 0);
      const double bowl_length = scale * (28 + M_PI * 60 + 28 + 36);
      EXPECT_NEAR(g.contours[static_cast<std::size_t>(bowl)].length, bowl_length,
                  0.1 * bowl_length);
      // The counter: one contour from an edge maximum back to itself, round its circle.
      int closed = 0;
      for (const auto& c : g.contours) {
        for (std::size_t k = 1; k < c.pixels.size(); ++k) {
          EXPECT_LE(std::max(std::abs(c.pixels[k].x - c.pixels[k - 1].x),
                             std::abs(c.pixels[k].y - c.pixels[k - 1].y)),
                    1);
        }
        if (c.a != c.b) continue;
        ++closed;
        EXPECT_EQ(g.graph.vertices[static_cast<std::size_t>(c.a)].type, 1);
        EXPECT_NEAR(c.length, 2 * M_PI * 24 * scale, 0.12 * 2 * M_PI * 24 * scale);
      }
      EXPECT_EQ(closed, 1);
      ++images;
    }
  }
  EXPECT_EQ(images, 24);
}

TEST(GraphExtraction, ARoundHoleIsOneClosedChainWithOneEdgeMaximum) {
  // A ring: two circles, no corners at all.
  testing::Shape ring;
  std::vector<cv::Point2d> outer;
  std::vector<cv::Point2d> inner;
  for (int k = 0; k < 200; ++k) {
    const double a = 2 * M_PI * k / 200;
    outer.push_back({60 * std::cos(a), 60 * std::sin(a)});
    inner.push_back({32 * std::cos(a), 32 * std::sin(a)});
  }
  ring.contours = {outer, inner};
  CellModel model;
  const auto img = testing::render({200, 200}, {testing::transformed(ring, 0, 1, {100.2, 99.7})},
                                   cv::Scalar(30, 30, 30), cv::Scalar(190, 190, 190));
  const auto cells = model.process(img);
  EXPECT_TRUE(cells.corners.empty());
  const auto g = extractGraph(cells, model.parameters());
  ASSERT_EQ(g.graph.vertices.size(), 2u);  // one edge maximum per circle
  ASSERT_EQ(g.graph.edges.size(), 2u);
  for (const auto& c : g.contours) {
    EXPECT_EQ(c.a, c.b);  // closed
    EXPECT_EQ(g.graph.vertices[static_cast<std::size_t>(c.a)].type, 1);
    // The chain runs round its circle: length close to the circumference.
    const double r = std::hypot(c.pixels[0].x - 100.2, c.pixels[0].y - 99.7);
    EXPECT_NEAR(c.length, 2 * M_PI * r, 0.12 * 2 * M_PI * r);
  }
}

/// 320 x 240 of blurred, contrast-stretched uniform noise (seeded).
cv::Mat blobs(std::uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat noise(240, 320, CV_8UC1);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.5);
  noise.convertTo(noise, CV_8U, 6.0, -6.0 * 128.0 + 128.0);
  return noise;
}

// Blurred, contrast-stretched noise: thousands of blobs, a corner or an edge maximum every few
// pixels. The work bound keeps the strongest vertices and says how many it dropped; a spent
// step budget ends following and says so; within the bound the graph is what it always was.
TEST(GraphExtraction, AFrameOfThousandsOfBlobsStopsAtTheDocumentedBoundAndSaysSo) {
  const cv::Mat noise = blobs(7);
  CellModel model;
  const auto cells = model.process(noise);
  std::printf("%zu corners in 320 x 240 of blobs\n", cells.corners.size());
  GraphExtractionParameters p;
  p.max_vertices = 300;
  // The bound must bite on the corners alone for what follows to hold.
  ASSERT_GT(cells.corners.size(), static_cast<std::size_t>(p.max_vertices));
  const auto unbounded = extractGraph(cells, model.parameters());
  EXPECT_FALSE(unbounded.truncated());

  const auto bounded = extractGraph(cells, model.parameters(), p);
  int corners_and_maxima = 0;
  for (const auto& v : bounded.graph.vertices) corners_and_maxima += v.type <= 1 ? 1 : 0;
  EXPECT_LE(corners_and_maxima, p.max_vertices);
  // Corners come first, strongest first: the 300 kept are corners; the other corners and
  // every edge maximum are dropped.
  EXPECT_GE(bounded.dropped_vertices, static_cast<int>(cells.corners.size()) - p.max_vertices);
  EXPECT_TRUE(bounded.truncated());
  for (const auto& v : bounded.graph.vertices) {
    if (v.type != 0) continue;
    bool among_strongest = false;
    for (std::size_t i = 0; i < static_cast<std::size_t>(p.max_vertices); ++i)
      among_strongest = among_strongest ||
                        (cells.corners[i].x == v.position.x && cells.corners[i].y == v.position.y);
    EXPECT_TRUE(among_strongest) << v.position;
  }

  GraphExtractionParameters none;
  none.max_steps_per_pixel = 0;
  const auto stopped = extractGraph(cells, model.parameters(), none);
  EXPECT_TRUE(stopped.steps_exhausted);
  EXPECT_TRUE(stopped.contours.empty());
}

// The thresholds follow the image's noise: sensor noise of standard deviation s gives C_avg^all
// a median of about 1.02 s (measured on flat images of 320 x 240, seeds of their own), and T_C
// becomes twice, T 1.5 times that. A clean image keeps the paper's T_C = 10 and T = 1; pure
// noise of 10 grey levels, which without the rule makes hundreds of edge maxima (its C_avg^all
// has its median at T_C), makes next to none; a dark plate on that noise stays one polygon of
// four corners.
TEST(GraphExtraction, ThresholdsFollowTheImagesNoiseAndAPlateOnNoiseStaysOnePolygon) {
  CellModel model;
  const auto edgeMaxima = [](const ExtractedGraph& g) {
    int n = 0;
    for (const auto& v : g.graph.vertices) n += v.type == 1 ? 1 : 0;
    return n;
  };
  for (const double sigma : {0.0, 5.0, 10.0}) {
    cv::Mat img(240, 320, CV_8UC3, cv::Scalar(180, 180, 180));
    if (sigma > 0.0) testing::addNoise(img, sigma, 11);
    const auto cells = model.process(img);
    const auto g = extractGraph(cells, model.parameters());
    GraphExtractionParameters fixed;
    fixed.noise_edge_factor = 0.0;
    fixed.noise_stop_factor = 0.0;
    const auto g_fixed = extractGraph(cells, model.parameters(), fixed);
    std::printf("noise %.0f: level %.3f, T_C %.2f, T %.2f; edge maxima %d (fixed thresholds: %d)\n",
                sigma, g.noise_level, g.edge_threshold, g.stop_threshold, edgeMaxima(g),
                edgeMaxima(g_fixed));
    if (sigma == 0.0) {
      EXPECT_LT(g.noise_level, 0.5);
      EXPECT_EQ(g.edge_threshold, 10.0);
      EXPECT_EQ(g.stop_threshold, 1.0);
      continue;
    }
    EXPECT_NEAR(g.noise_level, 1.02 * sigma, 0.1 * sigma);
    EXPECT_NEAR(g.edge_threshold, std::max(10.0, 2.0 * g.noise_level), 1e-12);
    EXPECT_NEAR(g.stop_threshold, 1.5 * g.noise_level, 1e-12);
    EXPECT_LE(edgeMaxima(g), 10);
    if (sigma == 10.0) {
      EXPECT_GT(edgeMaxima(g_fixed), 100);
    }
  }
  const auto plate = testing::transformed(testing::rectangle(60, 60), 0, 1.0, {160.3, 119.8});
  cv::Mat img =
      testing::render({320, 240}, {plate}, cv::Scalar(30, 30, 30), cv::Scalar(190, 190, 190));
  testing::addNoise(img, 10.0, 12);
  const auto g = extractGraph(model.process(img), model.parameters());
  const auto polygons = cornerPolygons(g.graph);
  ASSERT_EQ(polygons.size(), 1u);
  ASSERT_EQ(polygons[0].size(), 4u);
  for (const auto& c : plate.corners) {
    double best = 1e300;
    for (const auto& p : polygons[0]) best = std::min(best, std::hypot(p.x - c.x, p.y - c.y));
    EXPECT_LE(best, 1.5) << c;
  }
}

/// Two graphs are the same: vertices, edges and every contour pixel.
void expectSameGraph(const ExtractedGraph& a, const ExtractedGraph& b, const std::string& what) {
  ASSERT_EQ(a.graph.vertices.size(), b.graph.vertices.size()) << what;
  ASSERT_EQ(a.contours.size(), b.contours.size()) << what;
  for (std::size_t i = 0; i < a.graph.vertices.size(); ++i) {
    EXPECT_EQ(a.graph.vertices[i].position, b.graph.vertices[i].position) << what;
    EXPECT_EQ(a.graph.vertices[i].type, b.graph.vertices[i].type) << what;
  }
  for (std::size_t i = 0; i < a.contours.size(); ++i) {
    EXPECT_EQ(a.contours[i].a, b.contours[i].a) << what;
    EXPECT_EQ(a.contours[i].b, b.contours[i].b) << what;
    EXPECT_EQ(a.contours[i].pixels, b.contours[i].pixels) << what;
  }
  EXPECT_EQ(a.truncated(), b.truncated()) << what;
}

// The loop keeps one extractor (its per-pixel maps) for every frame of both cameras: each
// frame's graph is the one a fresh extraction gives, whatever came before it (a frame of
// thousands of blobs, one whose step budget ran out, another size).
TEST(GraphExtractor, EveryFrameGivesItsOwnGraphWhateverTheExtractorSawBefore) {
  const cv::Mat photo = avsa::testing::photographRgb({320, 240});
  ASSERT_FALSE(photo.empty()) << avsa::testing::kPhotograph;
  const auto plates = [](cv::Size size, double angle) {
    const double s = size.width / 320.0;
    return testing::render(
        size,
        {testing::transformed(testing::rectangle(90, 60), angle, s, {100 * s, 90 * s}),
         testing::transformed(testing::triangle(35), -angle, s, {230 * s, 150 * s})},
        {40, 40, 40}, {210, 210, 210});
  };
  const std::vector<std::pair<std::string, cv::Mat>> frames = {
      {"plates at 320x240", plates({320, 240}, 10.0)},
      {"blobs", blobs(11)},
      {"photograph", photo},
      {"plates turned", plates({320, 240}, 37.0)},
      {"plates at 160x120", plates({160, 120}, 20.0)},
      {"plates at 320x240 again", plates({320, 240}, 10.0)}};
  CellModel model;
  GraphExtractor every_frame;
  GraphExtractionParameters short_budget;
  short_budget.max_steps_per_pixel = 1;
  GraphExtractor budgeted(short_budget);
  std::size_t photo_vertices = 0;
  for (const auto& [what, image] : frames) {
    const auto cells = model.process(image);
    const auto fresh = extractGraph(cells, model.parameters());
    const auto kept = every_frame.extract(cells, model.parameters());
    expectSameGraph(kept, fresh, what);
    expectSameGraph(budgeted.extract(cells, model.parameters()),
                    extractGraph(cells, model.parameters(), short_budget), what + ", short budget");
    std::printf("%s: %zu vertices, %zu contours\n", what.c_str(), fresh.graph.vertices.size(),
                fresh.contours.size());
    if (what == "photograph") photo_vertices = fresh.graph.vertices.size();
  }
  EXPECT_GT(photo_vertices, 100u);  // a frame that leaves marks all over the maps
}

TEST(CornerPolygons, SidesSplitByEdgeMaximaCloseAndDanglingContoursArePeeled) {
  // A square 0-1-2-3 whose first side is split by an edge maximum (4), with a self-loop on it
  // and a contour dangling from corner 2 to a lone corner (5); a separate triangle 6-7-8; an
  // open chain of corners 9-10 joins nothing.
  AttributedGraph g;
  const std::vector<std::pair<cv::Point2d, int>> v = {
      {{0, 0}, 0},   {{40, 0}, 0},  {{40, 40}, 0},  {{0, 40}, 0},  {{20, 0}, 1}, {{70, 70}, 0},
      {{100, 0}, 0}, {{130, 0}, 0}, {{115, 26}, 0}, {{200, 0}, 0}, {{220, 0}, 0}};
  for (const auto& [p, type] : v) g.vertices.push_back({p, type});
  for (const auto& [a, b] : std::vector<std::pair<int, int>>{
           {0, 4}, {4, 1}, {4, 4}, {1, 2}, {2, 3}, {3, 0}, {2, 5}, {6, 7}, {7, 8}, {8, 6}, {9, 10}})
    g.edges.push_back({a, b, 1.0, 0.0, 0.0});
  const auto polys = cornerPolygons(g);
  ASSERT_EQ(polys.size(), 2u);
  const auto& sq = polys[0].size() == 4 ? polys[0] : polys[1];
  const auto& tri = polys[0].size() == 4 ? polys[1] : polys[0];
  ASSERT_EQ(sq.size(), 4u);
  ASSERT_EQ(tri.size(), 3u);
  // In order along the cycle: consecutive corners are 40 px apart (sides), never the diagonal.
  for (std::size_t i = 0; i < 4; ++i) {
    const cv::Point2d d = sq[i] - sq[(i + 1) % 4];
    EXPECT_NEAR(std::hypot(d.x, d.y), 40.0, 1e-9) << i;
  }
  for (const auto& p : tri) EXPECT_GE(p.x, 100.0);
}

}  // namespace
}  // namespace avsa::vision
