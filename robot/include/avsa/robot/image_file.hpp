#pragma once
// Reading image files with a bound on what they may make us allocate: the size in the file's
// header is checked before anything is decoded (a small PNG can declare 30000 x 30000).
#include <filesystem>
#include <opencv2/core.hpp>

namespace avsa::robot {

/// The largest image avsa decodes: 16384 pixels a side and 64 megapixels in all.
inline constexpr int kMaxImageSide = 16384;
inline constexpr long long kMaxImagePixels = 64LL << 20;

/// Reads a PNG, JPEG, BMP or PPM/PGM file as 8-bit RGB. Throws avsa::Error naming the file
/// when it is missing, of another format, larger than the bounds above or undecodable.
cv::Mat readRgbImage(const std::filesystem::path& file);

}  // namespace avsa::robot
