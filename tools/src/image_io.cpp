#include "image_io.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "avsa/robot/atomic_file.hpp"
#include "avsa/robot/error.hpp"

namespace avsa::tools {

void writePngAtomically(const std::filesystem::path& path, const cv::Mat& rgb) {
  cv::Mat bgr;
  if (rgb.channels() == 3) {
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  } else {
    bgr = rgb;
  }
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", bgr, png)) throw Error(path.string() + ": PNG encoding failed");
  writeFileAtomically(path, png);
}

}  // namespace avsa::tools
