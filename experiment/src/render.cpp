// `avsa render`: a posed model rendered off-screen (docs/rendering.md).
#include "avsa/experiment/render.hpp"

#include <spdlog/spdlog.h>

#include <charconv>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "avsa/common/atomic_file.hpp"
#include "avsa/common/error.hpp"
#include "avsa/experiment/parse.hpp"
#include "avsa/experiment/plots.hpp"
#include "avsa/experiment/png.hpp"
#include "avsa/robot/frames.hpp"
#include "avsa/sim/renderer.hpp"
#include "avsa/sim/world.hpp"

namespace avsa::experiment {
namespace {

nlohmann::json cameraJson(const robot::CameraImage& image, const robot::ReportFrame& report) {
  const auto& k = image.intrinsics;
  const Eigen::Vector3d p = image.world_from_camera.translation();
  const Eigen::Quaterniond q(image.world_from_camera.linear());
  const Eigen::Vector3d p_report = report.fromWorldCm(p);
  return {{"camera", image.camera},
          {"width", k.width},
          {"height", k.height},
          {"fx", k.fx},
          {"fy", k.fy},
          {"cx", k.cx},
          {"cy", k.cy},
          {"zoom", image.zoom},
          {"fovy_deg", robot::radToDeg(k.verticalFovRad())},
          {"fovx_deg", robot::radToDeg(k.horizontalFovRad())},
          {"position_world_m", {p.x(), p.y(), p.z()}},
          {"orientation_world_wxyz", {q.w(), q.x(), q.y(), q.z()}},
          {"position_report_cm", {p_report.x(), p_report.y(), p_report.z()}}};
}

}  // namespace

void renderModel(const RenderOptions& o) {
  const auto [width, height] = parseSize("--size", o.size);
  sim::RenderQuality quality;
  if (o.quality == "best") {
    quality = sim::RenderQuality::best();
  } else if (o.quality != "fast") {
    throw Error("--quality '" + o.quality + "': expected fast or best");
  }
  sim::World world(o.model);
  for (const auto& spec : o.joints) {
    const auto [name, degrees] = parseNamedNumber("--joint", spec, "body_yaw=30");
    const auto joint = robot::jointFromName(name);
    if (!joint) throw Error("--joint '" + spec + "': no joint named '" + name + "'");
    world.setJointTarget(*joint, robot::degToRad(degrees));
  }
  for (const auto& cam : world.cameraNames()) world.setZoom(cam, o.zoom);
  if (!world.settle(10.0)) spdlog::warn("the robot did not settle within 10 s of simulated time");

  sim::Renderer renderer(world, quality);
  std::vector<robot::CameraImage> images;
  if (o.stereo) {
    auto frame = renderer.renderStereo(world, width, height);
    images = {std::move(frame.left), std::move(frame.right)};
  } else {
    images.push_back(renderer.render(world, o.camera, width, height));
  }
  cv::Mat out;
  if (images.size() == 2) {
    cv::hconcat(images[0].rgb, images[1].rgb, out);
  } else {
    out = images[0].rgb;
  }
  AtomicFileSet outputs;  // the PNG and --info together or neither
  outputs.add(o.out, encodePng(o.out, out));

  nlohmann::json info = {{"model", o.model},
                         {"time_s", world.time()},
                         {"layout", o.stereo ? "left|right side by side" : "single camera"},
                         {"cameras", nlohmann::json::array()}};
  for (const auto& image : images) {
    info["cameras"].push_back(cameraJson(image, world.reportFrame()));
    spdlog::info("{}: {}x{} fx = {:.2f} px, fovy = {:.2f} deg, zoom {:.2f}", image.camera, width,
                 height, image.intrinsics.fx, robot::radToDeg(image.intrinsics.verticalFovRad()),
                 image.zoom);
  }
  if (!o.info.empty()) outputs.add(o.info, info.dump(2) + "\n");
  outputs.commit();
  spdlog::info("wrote {}", o.out);
}

}  // namespace avsa::experiment
