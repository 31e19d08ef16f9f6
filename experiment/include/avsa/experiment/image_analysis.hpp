#pragma once
// `avsa vision` and `avsa shape learn` as a library, shared by the CLI and the Python module.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "avsa/attention/loop.hpp"
#include "avsa/vision/stereo.hpp"

namespace avsa::experiment {

/// What `avsa vision` is asked for.
struct ImageAnalysisOptions {
  std::string image;
  std::string dump;
  std::string json;
  std::string models;
  std::vector<std::string> stereo;  ///< LEFT RIGHT
  std::string cameras;              ///< intrinsics and poses (avsa render --info)
  bool grey_only = false;
};

/// `avsa vision IMAGE`: the cell model's corners and the extracted graph (its symbolic table,
/// Fig. 6b) printed, the models matched; --dump's maps and --json's file written.
void analyseImage(const ImageAnalysisOptions& options);
/// `avsa vision --stereo LEFT RIGHT --cameras INFO`: Sect. 6.5 on the pair, printed and written.
void analyseStereoPair(const ImageAnalysisOptions& options);
/// `avsa shape learn`: the model graph of the object in a clean image, saved as `out_file`
/// (default NAME.yaml).
void learnShape(const std::string& image, const std::string& name, const std::string& out_file);

/// What the stereo analysis saw, for drawings.
struct StereoAnalysis {
  robot::StereoFrame frame;
  vision::StereoPerception perception;
};

/// Sect. 6.5 on a stereo pair (RGB, CV_8UC3): clusters in both images, paired by graph matching,
/// triangulated, named by `models`. `info` is an `avsa render --stereo --info` file's content
/// (`cameras_file` names it in errors). Returns {"objects": [...]} as `avsa vision --stereo
/// --json` writes it.
nlohmann::json stereoObjects(const cv::Mat& left_rgb, const cv::Mat& right_rgb,
                             const std::string& cameras_file, const nlohmann::json& info,
                             const std::vector<vision::ObjectModel>& models, bool grey,
                             StereoAnalysis* analysis = nullptr);

}  // namespace avsa::experiment
