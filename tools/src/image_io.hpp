#pragma once
#include <filesystem>

#include <opencv2/core.hpp>

namespace avsa::tools {

/// Writes an RGB image as PNG, atomically. Throws avsa::Error naming the path on failure.
void writePngAtomically(const std::filesystem::path& path, const cv::Mat& rgb);

}  // namespace avsa::tools
