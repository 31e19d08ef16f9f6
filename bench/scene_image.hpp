#pragma once
// The synthetic camera image the vision benchmarks share: a light background with a dark
// square (the violin's plate), a dark triangle (the flute's) and a round red shape.
#include <opencv2/imgproc.hpp>
#include <vector>

namespace avsa::bench {

/// A light scene with dark polygons and a round shape, as the cameras see the scenario.
inline cv::Mat sceneImage(int w, int h) {
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(200, 198, 190));
  const double s = w / 320.0;
  const std::vector<cv::Point> square = {{int(60 * s), int(60 * s)},
                                         {int(110 * s), int(62 * s)},
                                         {int(108 * s), int(112 * s)},
                                         {int(58 * s), int(110 * s)}};
  const std::vector<cv::Point> tri = {
      {int(200 * s), int(50 * s)}, {int(250 * s), int(130 * s)}, {int(160 * s), int(125 * s)}};
  cv::fillPoly(img, std::vector<std::vector<cv::Point>>{square, tri}, cv::Scalar(20, 20, 20),
               cv::LINE_AA);
  cv::circle(img, {int(120 * s), int(180 * s)}, int(30 * s), cv::Scalar(180, 40, 40), cv::FILLED,
             cv::LINE_AA);
  return img;
}

}  // namespace avsa::bench
