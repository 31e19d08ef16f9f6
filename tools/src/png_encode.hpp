#pragma once
// PNG encoding through libpng: the one image output of `avsa audio`, which runs without the
// OpenCV image codecs (their GDAL and codec libraries cost 0.3 s of dynamic linking per
// process, more than the audio analysis of a minute of sound).
#include <filesystem>
#include <vector>

#include <opencv2/core.hpp>

namespace avsa::tools {

/// An 8-bit RGB (3 channels) or grey (1 channel) image as PNG bytes; `path` names it in errors.
std::vector<unsigned char> encodePng(const std::filesystem::path& path, const cv::Mat& image);

}  // namespace avsa::tools
