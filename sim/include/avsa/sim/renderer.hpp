#pragma once
// Off-screen rendering of the World's cameras with OSMesa (no display needed).
//
// Cost on Mesa llvmpipe (docs/rendering.md; `bench/avsa_bench_render` prints it on the machine at
// hand): shadows and multisampling dominate. A 640 x 480 frame with MuJoCo's default 4096 shadow
// map and 4x multisampling takes several times as long as one with both off. RenderQuality::fast()
// (no shadows, 4x multisampling) is the default; best() is for figures and videos.
#include <memory>
#include <string_view>
#include <thread>

#include "avsa/robot/types.hpp"
#include "avsa/sim/world.hpp"

namespace avsa::sim {

struct RenderQuality {
  bool shadows = false;
  int shadow_map_size = 4096;  ///< texels per side of the shadow map (used when shadows are on)
  int multisamples = 0;        ///< MSAA samples of the off-screen buffer; 0 = off

  /// No shadows, 4x multisampling: a camera integrates light over each pixel's area; without
  /// it an axis-aligned edge moves in whole pixels and stereo loses its sub-pixel disparity
  /// (docs/rendering.md).
  static RenderQuality fast() { return {false, 4096, 4}; }
  static RenderQuality best() { return {true, 4096, 4}; }
};

/// An OSMesa context plus MuJoCo's render context for one World's model. All calls must come
/// from the thread that created it (OpenGL contexts are bound to a thread).
class Renderer {
 public:
  /// Creates the GL context for `world`'s model. Throws avsa::Error if OSMesa or MuJoCo's
  /// renderer cannot be set up.
  explicit Renderer(const World& world, RenderQuality quality = RenderQuality::fast());
  ~Renderer();
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Renders `camera` at width x height with its current zoom. Throws avsa::Error for an
  /// unknown camera, a size beyond the off-screen buffer, another World, or the wrong thread.
  robot::CameraImage render(const World& world, std::string_view camera, int width, int height);
  /// Renders the "left" and "right" cameras of the stereo pair at the World's current time.
  robot::StereoFrame renderStereo(const World& world, int width, int height,
                                  std::uint64_t sequence = 0);

  /// Throws avsa::Error if width x height does not fit the off-screen buffer.
  void checkSize(const World& world, int width, int height) const;
  [[nodiscard]] int maxWidth() const;
  [[nodiscard]] int maxHeight() const;
  [[nodiscard]] const RenderQuality& quality() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace avsa::sim
