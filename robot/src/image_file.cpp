#include "avsa/robot/image_file.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "avsa/common/error.hpp"

namespace avsa::robot {
namespace {

std::uint32_t be32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         p[3];
}
std::uint32_t be16(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 8) | p[1];
}
std::int32_t le32(const unsigned char* p) {
  return static_cast<std::int32_t>(std::uint32_t{p[0]} | (std::uint32_t{p[1]} << 8) |
                                   (std::uint32_t{p[2]} << 16) | (std::uint32_t{p[3]} << 24));
}

/// Width and height from the header; {-1, -1} when the header does not say.
std::pair<long long, long long> headerSize(const std::vector<unsigned char>& b) {
  const std::size_t n = b.size();
  static constexpr std::array<unsigned char, 8> kPng = {0x89, 'P',  'N',  'G',
                                                        '\r', '\n', 0x1a, '\n'};
  if (n >= 24 && std::equal(kPng.begin(), kPng.end(), b.begin()) &&
      std::string(b.begin() + 12, b.begin() + 16) == "IHDR")
    return {be32(&b[16]), be32(&b[20])};
  if (n >= 4 && b[0] == 0xFF && b[1] == 0xD8) {  // JPEG: the first start-of-frame marker
    std::size_t i = 2;
    while (i + 9 < n) {
      if (b[i] != 0xFF) return {-1, -1};
      const unsigned char m = b[i + 1];
      if (m == 0xFF) {
        ++i;
        continue;
      }
      const std::size_t len = be16(&b[i + 2]);
      const bool sof = m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC;
      if (sof) return {be16(&b[i + 7]), be16(&b[i + 5])};
      if (len < 2) return {-1, -1};
      i += 2 + len;
    }
    return {-1, -1};
  }
  if (n >= 26 && b[0] == 'B' && b[1] == 'M')
    return {std::abs(static_cast<long long>(le32(&b[18]))),
            std::abs(static_cast<long long>(le32(&b[22])))};
  if (n >= 3 && b[0] == 'P' && (b[1] == '5' || b[1] == '6')) {  // PGM / PPM
    // Skip the magic number, whitespace and comments, then read width and height.
    std::size_t i = 2;
    long long v[2] = {-1, -1};
    for (long long& x : v) {
      while (i < n && (std::isspace(b[i]) != 0 || b[i] == '#')) {
        if (b[i] == '#')
          while (i < n && b[i] != '\n') ++i;
        else
          ++i;
      }
      if (i >= n || std::isdigit(b[i]) == 0) return {-1, -1};
      x = 0;
      while (i < n && std::isdigit(b[i]) != 0 && x < (1LL << 40)) x = 10 * x + (b[i++] - '0');
    }
    return {v[0], v[1]};
  }
  return {-1, -1};
}

}  // namespace

cv::Mat readRgbImage(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw Error(file.string() + ": cannot read the image (expected an image file)");
  std::ifstream in(file, std::ios::binary);
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
  if (!in.eof() && in.fail()) throw Error(file.string() + ": cannot read the image");
  const auto [w, h] = headerSize(bytes);
  if (w < 0)
    throw Error(
        file.string() +
        ": cannot read the image: expected a PNG, JPEG, BMP or PPM/PGM file (no size in its "
        "header)");
  if (w < 1 || h < 1 || w > kMaxImageSide || h > kMaxImageSide || w * h > kMaxImagePixels)
    throw Error(file.string() + ": the header declares " + std::to_string(w) + " x " +
                std::to_string(h) + " pixels; expected 1 to " + std::to_string(kMaxImageSide) +
                " a side and at most 64 megapixels");
  cv::Mat bgr;
  try {
    bgr = cv::imdecode(bytes, cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    throw Error(file.string() + ": cannot decode the image (" + e.msg + ")");
  }
  if (bgr.empty()) throw Error(file.string() + ": cannot decode the image (damaged?)");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

}  // namespace avsa::robot
