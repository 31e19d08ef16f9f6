// What any MuJoCo program must do to get a camera's RGB image off-screen: its own OSMesa
// context, mjv_updateScene, mjr_render and mjr_readPixels, with the settings sim::Renderer uses
// (the given multisamples and shadows; no reflections, no skybox). The renderer's benchmark
// baseline, and the reference its test compares the renderer's bytes with.
#pragma once

#include <GL/osmesa.h>
#include <mujoco/mujoco.h>

#include <memory>
#include <stdexcept>
#include <vector>

namespace avsa::testing {

class BareMujocoRenderer {
 public:
  BareMujocoRenderer(const mjModel& model, int multisamples, bool shadows)
      : model_(mj_copyModel(nullptr, &model), mj_deleteModel),
        ctx_(OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 8, nullptr)),
        fb_(4 * 64 * 64) {
    if (!model_ || ctx_ == nullptr) {
      if (ctx_ != nullptr) OSMesaDestroyContext(ctx_);
      throw std::runtime_error("bare MuJoCo: no model or context");
    }
    model_->vis.quality.offsamples = multisamples;
    model_->vis.quality.shadowsize = shadows ? 4096 : 1;
    makeCurrent();
    mjv_defaultOption(&opt_);
    mjv_defaultScene(&scn_);
    mjr_defaultContext(&con_);
    mjv_makeScene(model_.get(), &scn_, 2000);
    mjr_makeContext(model_.get(), &con_, mjFONTSCALE_100);
    mjr_setBuffer(mjFB_OFFSCREEN, &con_);
    scn_.flags[mjRND_SHADOW] = shadows ? 1 : 0;
    scn_.flags[mjRND_REFLECTION] = 0;
    scn_.flags[mjRND_SKYBOX] = 0;
  }
  ~BareMujocoRenderer() {
    makeCurrent();
    mjr_freeContext(&con_);
    mjv_freeScene(&scn_);
    OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
    OSMesaDestroyContext(ctx_);
  }
  BareMujocoRenderer(const BareMujocoRenderer&) = delete;
  BareMujocoRenderer& operator=(const BareMujocoRenderer&) = delete;

  [[nodiscard]] int cameraId(const char* name) const {
    return mj_name2id(model_.get(), mjOBJ_CAMERA, name);
  }

  /// The camera's image of the state `data` (of a model like this one's), w x h RGB with its
  /// rows bottom-up as GL gives them, into rgb (3 w h bytes).
  void render(const mjData& data, int camera, int w, int h, unsigned char* rgb) {
    makeCurrent();
    mjvCamera cam;
    mjv_defaultCamera(&cam);
    cam.type = mjCAMERA_FIXED;
    cam.fixedcamid = camera;
    // mjv_updateScene only reads the data; its C signature is not const-correct.
    mjv_updateScene(model_.get(), const_cast<mjData*>(&data), &opt_, nullptr, &cam, mjCAT_ALL,
                    &scn_);
    const mjrRect vp{0, 0, w, h};
    mjr_render(vp, &scn_, &con_);
    mjr_readPixels(rgb, nullptr, vp, &con_);
  }

 private:
  void makeCurrent() { OSMesaMakeCurrent(ctx_, fb_.data(), GL_UNSIGNED_BYTE, 64, 64); }

  std::unique_ptr<mjModel, void (*)(mjModel*)> model_;
  OSMesaContext ctx_;
  std::vector<unsigned char> fb_;
  mjvScene scn_{};
  mjrContext con_{};
  mjvOption opt_{};
};

}  // namespace avsa::testing
