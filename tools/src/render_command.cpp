// avsa render MODEL (--camera NAME | --stereo) --size WxH --out FILE.png
#include <memory>

#include "avsa/common/error.hpp"
#include "avsa/experiment/render.hpp"
#include "commands.hpp"

namespace avsa::tools {

void addRenderCommand(CLI::App& app) {
  auto opts = std::make_shared<experiment::RenderOptions>();
  CLI::App* cmd = app.add_subcommand("render", "Render a model's cameras off-screen to PNG");
  cmd->add_option("MODEL", opts->model, "MJCF model file (e.g. models/flute_violin.xml)")
      ->required();
  auto* camera = cmd->add_option("--camera", opts->camera, "Render this camera (e.g. left)");
  auto* stereo =
      cmd->add_flag("--stereo", opts->stereo, "Render the left and right cameras side by side");
  camera->excludes(stereo);
  stereo->excludes(camera);
  cmd->add_option("--size", opts->size, "Image size per camera, WIDTHxHEIGHT")
      ->capture_default_str();
  cmd->add_option("--out", opts->out, "Output PNG file (written atomically)")->required();
  cmd->add_option("--info", opts->info,
                  "Also write the cameras' intrinsics and poses to this JSON file");
  cmd->add_option("--quality", opts->quality,
                  "fast (no shadows, 4x MSAA) or best (4096 shadow map, 4x MSAA)")
      ->capture_default_str();
  cmd->add_option("--joint", opts->joints,
                  "Pose a joint before rendering, NAME=DEGREES (repeatable), e.g. body_yaw=30");
  cmd->add_option("--zoom", opts->zoom, "Zoom factor of every camera (1 = wide)")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 100.0));
  cmd->callback([opts, camera, stereo] {
    if (camera->count() == 0 && stereo->count() == 0) {
      throw Error("render: give --camera NAME or --stereo");
    }
    experiment::renderModel(*opts);
  });
}

}  // namespace avsa::tools
