// Lighting relative to the model's (World::setLighting): OpenGL's lighting is linear in the
// lights' colours, so a wall unsaturated at both levels scales with them; directions turn
// about the vertical.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>

#include "avsa/common/error.hpp"
#include "avsa/sim/renderer.hpp"
#include "avsa/sim/world.hpp"

namespace avsa::sim {
namespace {

const std::string kScene = AVSA_MODELS_DIR "/flute_violin.xml";

/// Mean RGB of a 40 x 40 patch of the back wall above the violin plate (left camera, 320 x 240,
/// the robot at its zero pose).
cv::Scalar wallPatch(World& world, Renderer& renderer) {
  const auto image = renderer.render(world, "left", 320, 240);
  return cv::mean(image.rgb(cv::Rect(150, 20, 40, 40)));
}

TEST(Lighting, ScaleAndTintMultiplyTheRenderedIntensities) {
  World world(kScene);
  Renderer renderer(world);
  Lighting l;
  l.scale = 0.25;
  world.setLighting(l);
  const cv::Scalar quarter = wallPatch(world, renderer);
  l.scale = 0.5;
  world.setLighting(l);
  const cv::Scalar half = wallPatch(world, renderer);
  l.tint = {1.0, 0.5, 0.5};
  world.setLighting(l);
  const cv::Scalar tinted = wallPatch(world, renderer);
  std::printf("wall at scale 0.25: %.1f %.1f %.1f; 0.5: %.1f %.1f %.1f; tinted: %.1f %.1f %.1f\n",
              quarter[0], quarter[1], quarter[2], half[0], half[1], half[2], tinted[0], tinted[1],
              tinted[2]);
  for (int c = 0; c < 3; ++c) {
    ASSERT_LT(half[c], 250.0) << "saturated: the test needs an unclipped wall";
    EXPECT_NEAR(half[c] / quarter[c], 2.0, 0.03) << "channel " << c;
  }
  EXPECT_NEAR(tinted[0], half[0], 0.6);
  EXPECT_NEAR(tinted[1] / half[1], 0.5, 0.015);
  EXPECT_NEAR(tinted[2] / half[2], 0.5, 0.015);
  // The model's own lighting back.
  world.setLighting({});
  const cv::Scalar own = wallPatch(world, renderer);
  World fresh(kScene);
  Renderer fresh_renderer(fresh);
  const cv::Scalar original = wallPatch(fresh, fresh_renderer);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(own[c], original[c], 1e-9);
}

TEST(Lighting, RotationTurnsTheModelsLightsAboutTheVertical) {
  World world(kScene);
  const mjModel& m = world.model();
  ASSERT_GE(m.nlight, 1);
  std::vector<double> base(m.light_dir, m.light_dir + 3 * m.nlight);
  Lighting l;
  l.rotate_deg = 90.0;
  world.setLighting(l);
  world.setLighting(l);  // relative to the model's: the same call twice is one turn
  for (int i = 0; i < m.nlight; ++i) {
    EXPECT_NEAR(m.light_dir[3 * i], -base[static_cast<std::size_t>(3 * i + 1)], 1e-12);
    EXPECT_NEAR(m.light_dir[3 * i + 1], base[static_cast<std::size_t>(3 * i)], 1e-12);
    EXPECT_NEAR(m.light_dir[3 * i + 2], base[static_cast<std::size_t>(3 * i + 2)], 1e-12);
  }
}

TEST(Lighting, OutOfRangeValuesNameTheField) {
  World world(kScene);
  const auto expectThrow = [&](const Lighting& l, const std::string& field) {
    try {
      world.setLighting(l);
      ADD_FAILURE() << field << " accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("lighting." + field + ": expected"), std::string::npos)
          << e.what();
    }
  };
  Lighting l;
  l.scale = 0.0;
  expectThrow(l, "scale");
  l = {};
  l.rotate_deg = 200.0;
  expectThrow(l, "rotate_deg");
  l = {};
  l.tint = {1.0, -0.1, 1.0};
  expectThrow(l, "tint");
  l = {};
  l.scale = std::nan("");
  expectThrow(l, "scale");
}

}  // namespace
}  // namespace avsa::sim
