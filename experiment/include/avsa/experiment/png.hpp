#pragma once
// PNG output through libpng, so that `avsa audio` runs without OpenCV's image codecs and the
// many libraries they load (docs/audition.md, "avsa audio end to end").
#include <filesystem>
#include <vector>

#include <opencv2/core.hpp>

namespace avsa::experiment {

/// An 8-bit RGB (3 channels) or grey (1 channel) image as PNG bytes; `path` names it in errors.
std::vector<unsigned char> encodePng(const std::filesystem::path& path, const cv::Mat& image);
/// Writes an RGB image as PNG, atomically. Throws avsa::Error naming the path on failure.
void writePngAtomically(const std::filesystem::path& path, const cv::Mat& rgb);

}  // namespace avsa::experiment
