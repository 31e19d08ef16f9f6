#pragma once
// Evaluating interest points against exact ground truth: the homography a plane induces
// between two calibrated views, and the repeatability of a detector under it (Schmid, Mohr and
// Bauckhage 2000; Mikolajczyk et al. 2005).
#include <span>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "avsa/robot/types.hpp"

namespace avsa::vision {

/// The homography that maps pixels of view `a` to pixels of view `b` for points on the plane
/// through `plane_point` with normal `plane_normal` (world frame, metres): H = K_b (R - t n^T / d)
/// K_a^-1 with (R, t) taking a's optical frame to b's and n, d the plane in a's frame.
Eigen::Matrix3d planeHomography(const robot::CameraImage& a, const robot::CameraImage& b,
                                const Eigen::Vector3d& plane_point,
                                const Eigen::Vector3d& plane_normal);

/// H applied to a pixel.
cv::Point2d applyHomography(const Eigen::Matrix3d& h, const cv::Point2d& p);

struct Repeatability {
  int in_a = 0;      ///< points of a whose image under H lies inside b (at least margin px in)
  int in_b = 0;      ///< points of b whose preimage lies inside a
  int matched = 0;   ///< one-to-one pairs closer than eps after mapping
  double value = 0;  ///< matched / min(in_a, in_b); 0 when either is empty
};

/// Repeatability of points `a` (view a) and `b` (view b) under H (a to b): the points of each
/// view that the other also sees (more than `margin` px inside its border), paired one to one,
/// nearest first, when H(a_i) is within `eps` px of b_j.
Repeatability repeatability(std::span<const cv::Point2d> a, std::span<const cv::Point2d> b,
                            const Eigen::Matrix3d& h, cv::Size size_a, cv::Size size_b, double eps,
                            double margin = 0.0);

}  // namespace avsa::vision
