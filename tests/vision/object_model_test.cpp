#include "avsa/vision/object_model.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "avsa/common/error.hpp"

namespace avsa::vision {
namespace {

namespace fs = std::filesystem;

fs::path write(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p;
}

TEST(ObjectModel, RoundTripsAndChecksHandWrittenFiles) {
  const auto good =
      write("avsa_model_violin.yaml",
            "name: violin\nvertices: [[0, 0], [14, 0], [14, 14], [0, 14]]\n"
            "edges: [[0, 1], [1, 2], [2, 3], [3, 0]]\ntolerances: {angle_deg: 12, ratio: 1.2}\n");
  const ObjectModel m = loadObjectModel(good);
  EXPECT_EQ(m.name, "violin");
  EXPECT_EQ(m.graph.vertices.size(), 4u);
  EXPECT_EQ(m.graph.edges.size(), 4u);
  EXPECT_DOUBLE_EQ(m.tolerances.angle_deg, 12.0);
  EXPECT_DOUBLE_EQ(m.tolerances.ratio, 1.2);
  EXPECT_NEAR(m.graph.edges[0].length, 14.0, 1e-12);
  const fs::path again = fs::temp_directory_path() / "avsa_model_again.yaml";
  saveObjectModel(m, again);
  const ObjectModel back = loadObjectModel(again);
  EXPECT_EQ(back.graph.edges.size(), 4u);
  EXPECT_DOUBLE_EQ(back.tolerances.angle_deg, 12.0);

  const auto bad_edge =
      write("avsa_model_bad1.yaml", "name: x\nvertices: [[0, 0], [1, 0]]\nedges: [[0, 5]]\n");
  EXPECT_THAT([&] { (void)loadObjectModel(bad_edge); },
              ::testing::ThrowsMessage<Error>(::testing::AllOf(
                  ::testing::HasSubstr(bad_edge.string() + ":3"),
                  ::testing::HasSubstr("edges: expected indices of two different vertices"))));
  const auto bad_tol =
      write("avsa_model_bad2.yaml",
            "name: x\nvertices: [[0, 0], [1, 0]]\nedges: [[0, 1]]\ntolerances: {angel_deg: 3}\n");
  EXPECT_THAT([&] { (void)loadObjectModel(bad_tol); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("tolerances.angel_deg")));
  const auto bad_key = write("avsa_model_bad3.yaml",
                             "name: x\nvertices: [[0, 0], [1, 0]]\nedges: [[0, 1]]\ncolour: red\n");
  EXPECT_THAT(
      [&] { (void)loadObjectModel(bad_key); },
      ::testing::ThrowsMessage<Error>(::testing::HasSubstr("colour: expected a known key")));
}

}  // namespace
}  // namespace avsa::vision
