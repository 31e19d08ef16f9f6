#pragma once
// The corner stage of the cell model (Sect. 5), private to avsa_vision: localMaxima is public
// (cell_model.hpp); these refine and thin its corners.
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "avsa/vision/cell_model.hpp"

namespace avsa::vision {

/// Moves a corner to the strongest finest-scale E^all (`e_fine`, the image's size) within
/// `reach` pixels, sub-pixel.
void refineOnFinestScale(Corner& c, int reach, const cv::Mat& e_fine);
/// Foerstner's corner estimate: the point nearest, in least squares, to the edge lines through
/// every pixel of a disc of `radius`, sum g g^T (x - q) = 0, with each pixel's gradient from the
/// finest odd simple cells (`odd_fine`: per channel its N orientations, each the image with
/// `margin` on every side), g = sum_i O_i n_i (n_i the carrier direction of orientation i; 2/N
/// times that for a derivative filter), summed over the channels. It is the vertex of an L and
/// the saddle of an X, where the end-stopped peak lies inside an L by up to a pixel
/// (docs/vision.md). Iterated on a disc re-centred at each estimate; kept only where the disc
/// holds two edge directions (the smaller eigenvalue at least 5 % of the larger), the edge lines
/// meet in a point and the estimate stays within `reach` of the peak.
void foerstner(Corner& c, int reach, std::span<const std::vector<cv::Mat>> odd_fine, int radius,
               int margin);
/// Strongest first, a corner within `separation` of a stronger one is the same corner (0: all
/// kept); `width` x `height` is the image's size.
std::vector<Corner> separated(std::vector<Corner> in, double separation, int width, int height);

}  // namespace avsa::vision
