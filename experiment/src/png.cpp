#include "avsa/experiment/png.hpp"

#include <png.h>

#include <cstring>
#include <string>

#include "avsa/common/atomic_file.hpp"
#include "avsa/common/error.hpp"

namespace avsa::experiment {

std::vector<unsigned char> encodePng(const std::filesystem::path& path, const cv::Mat& image) {
  if (image.depth() != CV_8U || (image.channels() != 3 && image.channels() != 1) || image.empty())
    throw Error(path.string() + ": PNG encoding: expected an 8-bit RGB or grey image");
  const cv::Mat img = image.isContinuous() ? image : image.clone();
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(img.cols);
  png.height = static_cast<png_uint_32>(img.rows);
  png.format = img.channels() == 3 ? PNG_FORMAT_RGB : PNG_FORMAT_GRAY;
  const auto stride = static_cast<png_int_32>(img.step[0]);
  // The simplified API: a first call sizes the output, the second writes it.
  png_alloc_size_t size = 0;
  if (!png_image_write_to_memory(&png, nullptr, &size, 0, img.data, stride, nullptr))
    throw Error(path.string() + ": PNG encoding failed: " + png.message);
  std::vector<unsigned char> out(size);
  if (!png_image_write_to_memory(&png, out.data(), &size, 0, img.data, stride, nullptr))
    throw Error(path.string() + ": PNG encoding failed: " + png.message);
  out.resize(size);
  return out;
}

void writePngAtomically(const std::filesystem::path& path, const cv::Mat& rgb) {
  writeFileAtomically(path, encodePng(path, rgb));
}

}  // namespace avsa::experiment
