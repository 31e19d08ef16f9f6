#pragma once
// `avsa vision --stereo` as a library, shared by the CLI and the Python module.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "avsa/attention/loop.hpp"
#include "avsa/vision/stereo.hpp"

namespace avsa::tools {

/// What the stereo analysis saw, for drawings.
struct StereoAnalysis {
  robot::StereoFrame frame;
  attention::StereoPerception perception;
};

/// Sect. 6.5 on a stereo pair (RGB, CV_8UC3): clusters in both images, paired by graph matching,
/// triangulated, named by `models`. `info` is an `avsa render --stereo --info` file's content
/// (`cameras_file` names it in errors). Returns {"objects": [...]} as `avsa vision --stereo
/// --json` writes it.
nlohmann::json stereoObjects(const cv::Mat& left_rgb, const cv::Mat& right_rgb,
                             const std::string& cameras_file, const nlohmann::json& info,
                             const std::vector<vision::ObjectModel>& models, bool grey,
                             StereoAnalysis* analysis = nullptr);

}  // namespace avsa::tools
