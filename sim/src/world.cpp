#include "avsa/sim/world.hpp"

#include <mujoco/mujoco.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <mutex>

#include "avsa/common/error.hpp"

namespace avsa::sim {
namespace {

using robot::Joint;
using robot::kJointCount;
using robot::kJointNames;

[[noreturn]] void throwMujocoError(const char* msg) {
  throw Error(std::string("MuJoCo: ") + msg);
}
void logMujocoWarning(const char* msg) {
  spdlog::warn("MuJoCo: {}", msg);
}

std::string joinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out.empty() ? "(none)" : out;
}

}  // namespace

void installMujocoErrorHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = throwMujocoError;
    mju_user_warning = logMujocoWarning;
  });
}

void World::ModelDeleter::operator()(mjModel* m) const {
  mj_deleteModel(m);
}
void World::DataDeleter::operator()(mjData* d) const {
  mj_deleteData(d);
}

World::World(const std::filesystem::path& model_file) : model_file_(model_file) {
  installMujocoErrorHandlers();
  const std::string file = model_file.string();
  if (!std::filesystem::exists(model_file)) {
    throw Error(file + ": model file not found");
  }
  char error[1024] = "";
  try {
    model_.reset(mj_loadXML(file.c_str(), nullptr, error, sizeof(error)));
  } catch (const Error& e) {
    throw Error(file + ": " + e.what());
  }
  if (!model_) throw Error(file + ": MuJoCo could not load the model: " + error);
  data_.reset(mj_makeData(model_.get()));
  if (!data_) throw Error(file + ": MuJoCo could not allocate the model's data");

  const mjModel* m = model_.get();
  for (int i = 0; i < kJointCount; ++i) {
    const std::string name(kJointNames[i]);
    const int jid = mj_name2id(m, mjOBJ_JOINT, name.c_str());
    if (jid < 0 || m->jnt_type[jid] != mjJNT_HINGE || !m->jnt_limited[jid]) {
      throw Error(file + ": joint '" + name + "': expected a limited hinge joint of the robot");
    }
    const int aid = mj_name2id(m, mjOBJ_ACTUATOR, name.c_str());
    if (aid < 0 || m->actuator_trnid[2 * aid] != jid || !m->actuator_ctrllimited[aid]) {
      throw Error(file + ": actuator '" + name +
                  "': expected a position servo with a ctrlrange on joint '" + name + "'");
    }
    JointInfo& info = joints_[i];
    info.name = name;
    info.lower = m->jnt_range[2 * jid];
    info.upper = m->jnt_range[2 * jid + 1];
    info.ctrl_lower = m->actuator_ctrlrange[2 * aid];
    info.ctrl_upper = m->actuator_ctrlrange[2 * aid + 1];
    const auto speed = numeric("speed_limit_deg_s:" + name);
    if (speed.size() != 1 || !(speed[0] > 0.0)) {
      throw Error(file + ": custom numeric 'speed_limit_deg_s:" + name +
                  "': expected one positive value (deg/s)");
    }
    info.speed_limit = robot::degToRad(speed[0]);
    Servo& s = servos_[i];
    s.joint_id = jid;
    s.actuator_id = aid;
    s.qpos_adr = m->jnt_qposadr[jid];
    s.dof_adr = m->jnt_dofadr[jid];
    s.target = s.setpoint = m->qpos0[s.qpos_adr];
  }

  const auto one = [&](std::string_view name) {
    const auto v = numeric(name);
    if (v.size() != 1 || !(v[0] > 0.0)) {
      throw Error(file + ": custom numeric '" + std::string(name) +
                  "': expected one positive value");
    }
    return v[0];
  };
  zoom_max_ = one("zoom_max");
  zoom_rate_ = one("zoom_rate_per_s");
  moving_threshold_ = robot::degToRad(one("moving_threshold_deg_s"));
  if (zoom_max_ < 1.0) throw Error(file + ": custom numeric 'zoom_max': expected a value >= 1");

  for (int c = 0; c < m->ncam; ++c) {
    zooms_.push_back(Zoom{c, m->cam_fovy[c], 1.0, 1.0});
  }
  for (const char* cam : {"left", "right"}) {
    if (mj_name2id(m, mjOBJ_CAMERA, cam) < 0) {
      throw Error(file + ": camera '" + cam + "': the robot's stereo pair needs cameras named " +
                  "'left' and 'right' (found: " + joinNames(cameraNames()) + ")");
    }
  }
  mj_forward(m, data_.get());
  report_frame_ = robot::ReportFrame(
      0.5 * (cameraPose("left").translation() + cameraPose("right").translation()));
  const auto n = static_cast<std::size_t>(3 * m->nlight);
  light_base_.diffuse.assign(m->light_diffuse, m->light_diffuse + n);
  light_base_.ambient.assign(m->light_ambient, m->light_ambient + n);
  light_base_.specular.assign(m->light_specular, m->light_specular + n);
  light_base_.pos.assign(m->light_pos, m->light_pos + n);
  light_base_.dir.assign(m->light_dir, m->light_dir + n);
  std::copy_n(m->vis.headlight.diffuse, 3, light_base_.head_diffuse.begin());
  std::copy_n(m->vis.headlight.ambient, 3, light_base_.head_ambient.begin());
  std::copy_n(m->vis.headlight.specular, 3, light_base_.head_specular.begin());
}

std::optional<Lighting::Problem> Lighting::check() const {
  if (!(scale >= 0.05 && scale <= 4.0)) return Problem{"scale", "0.05 to 4"};
  if (!(rotate_deg >= -180.0 && rotate_deg <= 180.0))
    return Problem{"rotate_deg", "-180 to 180 degrees"};
  for (const double c : tint) {
    if (!(c >= 0.0 && c <= 2.0)) return Problem{"tint", "three factors 0 to 2 (r, g, b)"};
  }
  return std::nullopt;
}

void World::setLighting(const Lighting& lighting) {
  if (const auto p = lighting.check())
    throw Error(model_file_.string() + ": lighting." + p->field + ": expected " + p->expected);
  mjModel* m = model_.get();
  const double a = robot::degToRad(lighting.rotate_deg);
  const double c = std::cos(a);
  const double s = std::sin(a);
  const auto colour = [&](float base, int channel) {
    return static_cast<float>(base * lighting.scale *
                              lighting.tint[static_cast<std::size_t>(channel)]);
  };
  for (int i = 0; i < m->nlight; ++i) {
    for (int k = 0; k < 3; ++k) {
      const auto j = static_cast<std::size_t>(3 * i + k);
      m->light_diffuse[j] = colour(light_base_.diffuse[j], k);
      m->light_ambient[j] = colour(light_base_.ambient[j], k);
      m->light_specular[j] = colour(light_base_.specular[j], k);
    }
    // About the world's z axis: positions (of point and spot lights) and directions.
    const auto turn = [&](const std::vector<double>& base, double* out) {
      const auto j = static_cast<std::size_t>(3 * i);
      out[3 * i] = c * base[j] - s * base[j + 1];
      out[3 * i + 1] = s * base[j] + c * base[j + 1];
      out[3 * i + 2] = base[j + 2];
    };
    turn(light_base_.pos, m->light_pos);
    turn(light_base_.dir, m->light_dir);
  }
  for (int k = 0; k < 3; ++k) {
    m->vis.headlight.diffuse[k] = colour(light_base_.head_diffuse[static_cast<std::size_t>(k)], k);
    m->vis.headlight.ambient[k] = colour(light_base_.head_ambient[static_cast<std::size_t>(k)], k);
    m->vis.headlight.specular[k] =
        colour(light_base_.head_specular[static_cast<std::size_t>(k)], k);
  }
  mj_forward(m, data_.get());  // lights' world poses (light_xpos, light_xdir) from the model's
}

World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

robot::Timestamp World::time() const {
  return data_->time;
}
double World::timestep() const {
  return model_->opt.timestep;
}

void World::step(double seconds) {
  if (!(seconds >= 0.0)) throw Error("World::step: expected a non-negative duration");
  const auto n = std::llround(seconds / timestep());
  for (long long i = 0; i < n; ++i) stepOnce();
  // Kinematics (and so camera poses and rendered geometry) for the state at time().
  mj_forward(model_.get(), data_.get());
}

bool World::settle(double max_seconds) {
  const double dt = 0.01;
  for (double t = 0.0; t < max_seconds; t += dt) {
    if (!isMoving()) return true;
    step(dt);
  }
  return !isMoving();
}

void World::stepOnce() {
  const double dt = timestep();
  mjData* d = data_.get();
  for (int i = 0; i < kJointCount; ++i) {
    Servo& s = servos_[i];
    const double max_delta = joints_[i].speed_limit * dt;
    s.setpoint += std::clamp(s.target - s.setpoint, -max_delta, max_delta);
    d->ctrl[s.actuator_id] = s.setpoint;
  }
  std::array<double, kJointCount> speed_before{};
  for (int i = 0; i < kJointCount; ++i) speed_before[i] = d->qvel[servos_[i].dof_adr];
  mj_step(model_.get(), d);
  for (int i = 0; i < kJointCount; ++i) {
    Servo& s = servos_[i];
    const double q = d->qpos[s.qpos_adr];
    const bool beyond_upper = q > joints_[i].upper;
    const bool beyond_lower = q < joints_[i].lower;
    const bool beyond = beyond_upper || beyond_lower;
    if (beyond && !s.was_beyond) {
      stopper_hits_.push_back(
          StopperHit{d->time - dt, static_cast<Joint>(i), beyond_upper, std::abs(speed_before[i])});
    }
    s.was_beyond = beyond;
  }
  for (Zoom& z : zooms_) {
    const double max_delta = zoom_rate_ * dt;
    z.current += std::clamp(z.target - z.current, -max_delta, max_delta);
    applyZoomToModel(z);
  }
}

void World::applyZoomToModel(Zoom& z) {
  // Zoom scales the focal length: tan(fovy / 2) shrinks by the zoom factor.
  const double half = std::atan(std::tan(0.5 * robot::degToRad(z.wide_fovy_deg)) / z.current);
  model_->cam_fovy[z.camera_id] = robot::radToDeg(2.0 * half);
}

const JointInfo& World::joint(Joint j) const {
  return joints_[robot::index(j)];
}

void World::setJointTarget(Joint j, double rad) {
  const JointInfo& info = joint(j);
  if (!std::isfinite(rad)) throw Error("joint '" + info.name + "': target is not a finite number");
  servos_[robot::index(j)].target = std::clamp(rad, info.ctrl_lower, info.ctrl_upper);
}

void World::setJointPosition(Joint j, double rad) {
  const JointInfo& info = joint(j);
  if (!std::isfinite(rad)) throw Error("joint '" + info.name + "': position is not a finite number");
  Servo& s = servos_[robot::index(j)];
  const double q = std::clamp(rad, info.lower, info.upper);
  data_->qpos[s.qpos_adr] = q;
  data_->qvel[s.dof_adr] = 0.0;
  s.target = s.setpoint = q;
  s.was_beyond = false;
  mj_forward(model_.get(), data_.get());
}

void World::command(const robot::GazeCommand& cmd) {
  const auto apply = [&](const std::optional<double>& v, std::initializer_list<Joint> joints) {
    if (!v) return;
    for (Joint j : joints) setJointTarget(j, *v);
  };
  apply(cmd.body_yaw, {Joint::kBodyYaw});
  apply(cmd.neck_pan, {Joint::kNeckPan});
  apply(cmd.neck_tilt, {Joint::kNeckTilt});
  apply(cmd.neck_roll, {Joint::kNeckRoll});
  apply(cmd.camera_pan, {Joint::kCamLeftPan, Joint::kCamRightPan});
  apply(cmd.camera_tilt, {Joint::kCamLeftTilt, Joint::kCamRightTilt});
  if (cmd.zoom) {
    setZoom("left", *cmd.zoom);
    setZoom("right", *cmd.zoom);
  }
}

double World::jointPosition(Joint j) const {
  return data_->qpos[servos_[robot::index(j)].qpos_adr];
}
double World::jointVelocity(Joint j) const {
  return data_->qvel[servos_[robot::index(j)].dof_adr];
}

Eigen::Vector3d World::jointAnchor(Joint j) const {
  return Eigen::Vector3d(data_->xanchor + 3 * servos_[robot::index(j)].joint_id);
}

robot::JointState World::jointState() const {
  robot::JointState s;
  s.t = time();
  for (int i = 0; i < kJointCount; ++i) {
    const Servo& servo = servos_[i];
    s.position[i] = data_->qpos[servo.qpos_adr];
    s.velocity[i] = data_->qvel[servo.dof_adr];
    s.target[i] = servo.target;
    s.moving[i] = std::abs(s.velocity[i]) > moving_threshold_ || servo.setpoint != servo.target;
  }
  s.zoom_left = zoom("left");
  s.zoom_right = zoom("right");
  return s;
}

bool World::isMoving() const {
  const bool zooming = std::any_of(zooms_.begin(), zooms_.end(),
                                   [](const Zoom& z) { return z.current != z.target; });
  return zooming || jointState().anyMoving();
}

std::vector<StopperHit> World::takeStopperHits() {
  return std::exchange(stopper_hits_, {});
}

int World::requireId(int type, std::string_view name, std::string_view what) const {
  const int id = mj_name2id(model_.get(), type, std::string(name).c_str());
  if (id < 0) {
    throw Error(model_file_.string() + ": no " + std::string(what) + " named '" +
                std::string(name) + "'");
  }
  return id;
}

int World::cameraId(std::string_view camera) const {
  const int id = mj_name2id(model_.get(), mjOBJ_CAMERA, std::string(camera).c_str());
  if (id < 0) {
    throw Error(model_file_.string() + ": no camera named '" + std::string(camera) +
                "' (cameras: " + joinNames(cameraNames()) + ")");
  }
  return id;
}

std::vector<std::string> World::cameraNames() const {
  std::vector<std::string> names;
  for (int c = 0; c < model_->ncam; ++c) {
    const char* n = mj_id2name(model_.get(), mjOBJ_CAMERA, c);
    names.emplace_back(n != nullptr ? n : "#" + std::to_string(c));
  }
  return names;
}

const World::Zoom& World::zoomOf(std::string_view camera) const {
  return zooms_[static_cast<std::size_t>(cameraId(camera))];
}

void World::setZoom(std::string_view camera, double zoom) {
  if (!std::isfinite(zoom)) throw Error("camera '" + std::string(camera) + "': zoom is not finite");
  auto& z = zooms_[static_cast<std::size_t>(cameraId(camera))];
  z.target = std::clamp(zoom, 1.0, zoom_max_);
}

void World::setZoomNow(std::string_view camera, double zoom) {
  setZoom(camera, zoom);
  auto& z = zooms_[static_cast<std::size_t>(cameraId(camera))];
  z.current = z.target;
  applyZoomToModel(z);
  mj_forward(model_.get(), data_.get());
}

double World::zoom(std::string_view camera) const {
  return zoomOf(camera).current;
}

double World::cameraFovy(std::string_view camera) const {
  return robot::degToRad(model_->cam_fovy[cameraId(camera)]);
}

Eigen::Isometry3d World::cameraPose(std::string_view camera) const {
  const int id = cameraId(camera);
  Eigen::Matrix3d r_mj;  // columns: MuJoCo camera axes (x right, y up, looks along -z) in world
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) r_mj(row, col) = data_->cam_xmat[9 * id + 3 * row + col];
  }
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  // Optical frame: x right, y down, z forward = MuJoCo's (x, -y, -z).
  pose.linear() = r_mj * Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  pose.translation() = Eigen::Vector3d(data_->cam_xpos + 3 * id);
  return pose;
}

void World::setMocapPose(std::string_view body, const Eigen::Vector3d& position,
                         const Eigen::Quaterniond& orientation) {
  const int id = requireId(mjOBJ_BODY, body, "body");
  const int mocap = model_->body_mocapid[id];
  if (mocap < 0) {
    throw Error(model_file_.string() + ": body '" + std::string(body) +
                "' is not a mocap body (declare it with mocap=\"true\" to move it by script)");
  }
  const Eigen::Quaterniond q = orientation.normalized();
  for (int k = 0; k < 3; ++k) data_->mocap_pos[3 * mocap + k] = position[k];
  data_->mocap_quat[4 * mocap + 0] = q.w();
  data_->mocap_quat[4 * mocap + 1] = q.x();
  data_->mocap_quat[4 * mocap + 2] = q.y();
  data_->mocap_quat[4 * mocap + 3] = q.z();
  mj_forward(model_.get(), data_.get());
}

namespace {
Eigen::Isometry3d poseFrom(const mjtNum* pos, const mjtNum* mat) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) pose.linear()(row, col) = mat[3 * row + col];
  }
  pose.translation() = Eigen::Vector3d(pos);
  return pose;
}
}  // namespace

Eigen::Isometry3d World::bodyPose(std::string_view body) const {
  const int id = requireId(mjOBJ_BODY, body, "body");
  return poseFrom(data_->xpos + 3 * id, data_->xmat + 9 * id);
}

Eigen::Isometry3d World::sitePose(std::string_view site) const {
  const int id = requireId(mjOBJ_SITE, site, "site");
  return poseFrom(data_->site_xpos + 3 * id, data_->site_xmat + 9 * id);
}

std::vector<double> World::numeric(std::string_view name) const {
  const int id = mj_name2id(model_.get(), mjOBJ_NUMERIC, std::string(name).c_str());
  if (id < 0) {
    throw Error(model_file_.string() + ": custom numeric '" + std::string(name) +
                "' is missing (see models/sig.xml)");
  }
  const int adr = model_->numeric_adr[id];
  return {model_->numeric_data + adr, model_->numeric_data + adr + model_->numeric_size[id]};
}

}  // namespace avsa::sim
