// glBindFramebuffer and glBlitFramebuffer (GL 3.0) from libOSMesa, which exports them.
#define GL_GLEXT_PROTOTYPES
#include "avsa/sim/renderer.hpp"

#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>
#include <mujoco/mujoco.h>

#include <opencv2/core.hpp>
#include <vector>

#include "avsa/common/error.hpp"

namespace avsa::sim {
namespace {

/// RAII owner of an OSMesa context and the (unused, tiny) default framebuffer it needs;
/// MuJoCo renders into its own off-screen framebuffer object.
class OsMesaContext {
 public:
  OsMesaContext()
      : ctx_(OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 8, nullptr)), buffer_(4 * 64 * 64) {
    if (ctx_ == nullptr) throw Error("OSMesa: cannot create an off-screen GL context");
    makeCurrent();
  }
  ~OsMesaContext() {
    if (ctx_ == nullptr) return;
    // Release the context first so that Mesa frees the framebuffer bound to it.
    if (OSMesaGetCurrentContext() == ctx_) OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
    OSMesaDestroyContext(ctx_);
  }
  OsMesaContext(const OsMesaContext&) = delete;
  OsMesaContext& operator=(const OsMesaContext&) = delete;

  void makeCurrent() {
    if (OSMesaGetCurrentContext() == ctx_) return;
    if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, 64, 64)) {
      throw Error("OSMesa: cannot make the GL context current");
    }
  }

 private:
  OSMesaContext ctx_;
  std::vector<unsigned char> buffer_;
};

}  // namespace

struct Renderer::Impl {
  Impl(const World& world, RenderQuality q) : quality(q), model(&world.model()) {
    if (q.multisamples < 0 || q.shadow_map_size < 1) {
      throw Error("render quality: expected multisamples >= 0 and shadow_map_size >= 1");
    }
    installMujocoErrorHandlers();
    // mjr_makeContext reads the buffer settings from the model: make them from a copy that
    // carries the requested quality, leaving the World's model untouched.
    std::unique_ptr<mjModel, void (*)(mjModel*)> copy(mj_copyModel(nullptr, model), mj_deleteModel);
    copy->vis.quality.offsamples = q.multisamples;
    copy->vis.quality.shadowsize = q.shadows ? q.shadow_map_size : 1;
    mjv_defaultOption(&option);
    for (int g = 0; g < mjNGROUP; ++g) option.sitegroup[g] = 0;  // sites are not in images
    mjv_defaultScene(&scene);
    mjr_defaultContext(&context);
    try {
      mjv_makeScene(copy.get(), &scene, 2000);
      mjr_makeContext(copy.get(), &context, mjFONTSCALE_100);
    } catch (const Error& e) {
      release();
      throw Error(std::string("renderer: ") + e.what());
    }
    mjr_setBuffer(mjFB_OFFSCREEN, &context);
    if (context.currentBuffer != mjFB_OFFSCREEN) {
      release();
      throw Error("renderer: the off-screen framebuffer is not supported by this GL context");
    }
    scene.flags[mjRND_SHADOW] = q.shadows ? 1 : 0;
    scene.flags[mjRND_REFLECTION] = 0;
    scene.flags[mjRND_SKYBOX] = 0;
  }
  ~Impl() { release(); }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  void release() {
    gl.makeCurrent();
    mjr_freeContext(&context);
    mjv_freeScene(&scene);
  }

  void check(const World& world, int width, int height) const {
    if (std::this_thread::get_id() != thread) {
      throw Error("renderer: called from a thread other than the one that created it");
    }
    if (&world.model() != model) {
      throw Error("renderer: made for another World's model");
    }
    checkSize(world, width, height);
  }

  void checkSize(const World& world, int width, int height) const {
    if (width < 1 || height < 1 || width > context.offWidth || height > context.offHeight) {
      throw Error("renderer: image size " + std::to_string(width) + "x" + std::to_string(height) +
                  " is outside 1x1.." + std::to_string(context.offWidth) + "x" +
                  std::to_string(context.offHeight) +
                  " (raise <visual><global offwidth offheight> in " + world.modelFile().string() +
                  ")");
    }
  }

  RenderQuality quality;
  const mjModel* model;
  std::thread::id thread = std::this_thread::get_id();
  OsMesaContext gl;
  mjvOption option{};
  mjvScene scene{};
  mjrContext context{};
  std::vector<unsigned char> pixels;
};

Renderer::Renderer(const World& world, RenderQuality quality)
    : impl_(std::make_unique<Impl>(world, quality)) {}
Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;

int Renderer::maxWidth() const {
  return impl_->context.offWidth;
}
void Renderer::checkSize(const World& world, int width, int height) const {
  impl_->checkSize(world, width, height);
}
int Renderer::maxHeight() const {
  return impl_->context.offHeight;
}
const RenderQuality& Renderer::quality() const {
  return impl_->quality;
}

robot::CameraImage Renderer::render(const World& world, std::string_view camera, int width,
                                    int height) {
  Impl& r = *impl_;
  r.check(world, width, height);
  const int cam_id = world.cameraId(camera);
  r.gl.makeCurrent();

  mjvCamera cam;
  mjv_defaultCamera(&cam);
  cam.type = mjCAMERA_FIXED;
  cam.fixedcamid = cam_id;
  // mjv_updateScene only reads the data; its C signature is not const-correct.
  mjv_updateScene(&world.model(), const_cast<mjData*>(&world.data()), &r.option, nullptr, &cam,
                  mjCAT_ALL, &r.scene);
  const mjrRect viewport{0, 0, width, height};
  mjr_render(viewport, &r.scene, &r.context);

  // What mjr_readPixels does (resolve the multisamples, read), but read as RGBA: Mesa reads
  // RGBA straight and RGB through a slow path, with the same bytes (docs/rendering.md).
  // Errors MuJoCo's own calls may have left are not this read's (at most one flag per kind).
  for (int i = 0; i < 16 && glGetError() != GL_NO_ERROR; ++i) {
  }
  if (r.context.offSamples > 0) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, r.context.offFBO);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, r.context.offFBO_r);
    glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, r.context.offFBO_r);
  } else {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, r.context.offFBO);
  }
  r.pixels.resize(static_cast<std::size_t>(4 * width * height));
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, r.pixels.data());
  mjr_restoreBuffer(&r.context);
  if (glGetError() != GL_NO_ERROR) throw Error("renderer: reading the off-screen buffer failed");
  robot::CameraImage image;
  image.camera = std::string(camera);
  image.rgb.create(height, width, CV_8UC3);
  // OpenGL's rows run bottom-up; images run top-down.
  for (int row = 0; row < height; ++row) {
    const unsigned char* src =
        r.pixels.data() + static_cast<std::size_t>(4 * width * (height - 1 - row));
    unsigned char* dst = image.rgb.ptr<unsigned char>(row);
    for (int x = 0; x < width; ++x) {
      dst[3 * x] = src[4 * x];
      dst[3 * x + 1] = src[4 * x + 1];
      dst[3 * x + 2] = src[4 * x + 2];
    }
  }
  image.intrinsics =
      robot::CameraIntrinsics::fromVerticalFov(world.cameraFovy(camera), width, height);
  image.world_from_camera = world.cameraPose(camera);
  image.zoom = world.zoom(camera);
  return image;
}

robot::StereoFrame Renderer::renderStereo(const World& world, int width, int height,
                                          std::uint64_t sequence) {
  robot::StereoFrame frame;
  frame.t = world.time();
  frame.sequence = sequence;
  frame.left = render(world, "left", width, height);
  frame.right = render(world, "right", width, height);
  return frame;
}

}  // namespace avsa::sim
