#pragma once
// `avsa render` as a library (docs/rendering.md).
#include <string>
#include <vector>

namespace avsa::experiment {

struct RenderOptions {
  std::string model;
  std::string camera;
  bool stereo = false;
  std::string size = "640x480";
  std::string out;
  std::string info;
  std::string quality = "fast";
  std::vector<std::string> joints;
  double zoom = 1.0;
};

/// Poses the model's robot, sets the zoom, lets the servos settle in simulated time and renders
/// one camera or both side by side to a PNG (and the cameras' intrinsics and poses to `info`).
void renderModel(const RenderOptions& options);

}  // namespace avsa::experiment
