#include "avsa/robot/frames.hpp"

#include <gtest/gtest.h>

namespace avsa::robot {
namespace {

// The camera midpoint of models/sig.xml at the zero pose (head centre z = 1.20, lenses 0.10 m in
// front of it).
const Eigen::Vector3d kOrigin(0.10, 0.0, 1.20);

TEST(ReportFrame, ViolinGroundTruthMapsToTheSceneFilePosition) {
  const ReportFrame frame(kOrigin);
  // docs/architecture.md, "The flute/violin scenario": violin at (27, -38, 183) cm in the report
  // frame; x right = -y world, y up = z world, z depth = x world.
  const Eigen::Vector3d world = frame.toWorldFromCm({27, -38, 183});
  EXPECT_NEAR(world.x(), 0.10 + 1.83, 1e-12);
  EXPECT_NEAR(world.y(), -0.27, 1e-12);
  EXPECT_NEAR(world.z(), 1.20 - 0.38, 1e-12);
  const Eigen::Vector3d back = frame.fromWorldCm(world);
  EXPECT_NEAR((back - Eigen::Vector3d(27, -38, 183)).norm(), 0.0, 1e-9);
}

TEST(ReportFrame, RotationIsOrthonormalAndTheReportFrameLeftHanded) {
  const Eigen::Matrix3d r = ReportFrame::worldFromReportRotation();
  EXPECT_NEAR((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-15);
  // The paper's frame (x right, y up, z depth) is left-handed, unlike the REP-103 world.
  EXPECT_NEAR(r.determinant(), -1.0, 1e-15);
}

TEST(AttentionAngles, AzimuthPositiveRightElevationPositiveUp) {
  const auto right = attentionAngles({1.0, 0.0, 1.0});
  EXPECT_NEAR(right.h_deg, 45.0, 1e-12);
  EXPECT_NEAR(right.v_deg, 0.0, 1e-12);
  const auto up = attentionAngles({0.0, 1.0, 1.0});
  EXPECT_NEAR(up.h_deg, 0.0, 1e-12);
  EXPECT_NEAR(up.v_deg, 45.0, 1e-12);
  // The violin at t = 0 seen from the origin: atan(27 / 183) right, atan(38 / 184.98) down.
  const auto violin = attentionAngles({27, -38, 183});
  EXPECT_NEAR(violin.h_deg, 8.3929, 1e-3);
  EXPECT_NEAR(violin.v_deg, -11.6086, 1e-3);
}

TEST(AttentionAngles, DirectionFromAnglesInvertsThem) {
  for (double h = -170; h <= 170; h += 17) {
    for (double v = -80; v <= 80; v += 16) {
      const auto a = attentionAngles(directionFromAngles({h, v}));
      EXPECT_NEAR(a.h_deg, h, 1e-9);
      EXPECT_NEAR(a.v_deg, v, 1e-9);
      EXPECT_NEAR(directionFromAngles({h, v}).norm(), 1.0, 1e-12);
    }
  }
}

}  // namespace
}  // namespace avsa::robot
