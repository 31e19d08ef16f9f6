#pragma once
#include <filesystem>
#include <vector>

#include <opencv2/core.hpp>

#include "avsa/vision/graph_extraction.hpp"
#include "png_encode.hpp"  // encodePng

namespace avsa::tools {

/// Writes an RGB image as PNG, atomically. Throws avsa::Error naming the path on failure.
void writePngAtomically(const std::filesystem::path& path, const cv::Mat& rgb);

/// The extracted graph over the image (Fig. 6a): contours dark grey, corners white squares with
/// a black border, edge maxima black squares with a white border. Draws into `rgb`.
void drawGraphOnto(cv::Mat& rgb, const vision::ExtractedGraph& g);
/// A copy of `rgb` with the graph drawn.
cv::Mat drawGraph(const cv::Mat& rgb, const vision::ExtractedGraph& g);

}  // namespace avsa::tools
