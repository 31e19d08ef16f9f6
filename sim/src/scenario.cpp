#include "avsa/sim/scenario.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "avsa/common/error.hpp"
#include "avsa/common/yaml_reader.hpp"
#include "polygon.hpp"
#include "scenario_fields.hpp"

namespace avsa::sim {
namespace {

namespace fs = std::filesystem;
using namespace scenario_fields;

/// "timeline[3].wait" -> "timeline.3.wait": a field name as a --set path.
std::string dotted(const std::string& field) {
  std::string out;
  for (const char c : field) {
    if (c == '[') {
      out += '.';
    } else if (c != ']') {
      out += c;
    }
  }
  return out;
}

/// Where a field's value came from when a --set override gave it: the --set (the file has no
/// line for it).
Reader::Origin overrideOrigin(std::span<const ScenarioOverride> overrides) {
  return [overrides](const std::string& field) -> std::optional<std::string> {
    std::string f = dotted(field);
    if (f.rfind("scenario.", 0) == 0) f.erase(0, 9);  // the file's top-level keys
    for (const auto& o : overrides) {
      const bool inside = f == o.path || f.rfind(o.path + ".", 0) == 0;
      const bool around = o.path.rfind(f + ".", 0) == 0;
      if (inside || around)  // a long value (a speech text) is shown by its start
        return "--set " + o.path + "=" +
               (o.value.size() <= 60 ? o.value : o.value.substr(0, 57) + "...");
    }
    return std::nullopt;
  };
}

/// vertices_cm: [[x, y], ...], 3 to 64 corners of a simple polygon, each within 250 cm.
std::vector<Eigen::Vector2d> parsePolygon(const Reader& r, const YAML::Node& n,
                                          const std::string& field) {
  if (!n || !n.IsSequence() || n.size() < 3 || n.size() > 64)
    r.fail(n, field, "a list of 3 to 64 corners [x, y] in cm (x right, y up)");
  std::vector<Eigen::Vector2d> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string f = field + "[" + std::to_string(i) + "]";
    if (!n[i].IsSequence() || n[i].size() != 2) r.fail(n[i], f, "a corner [x, y] in cm");
    const Eigen::Vector2d p(r.number(n[i][0], f + "[0]"), r.number(n[i][1], f + "[1]"));
    if (p.cwiseAbs().maxCoeff() > 250.0) r.fail(n[i], f, "within 250 cm of the object's centre");
    out.push_back(p);
  }
  if (const auto problem = simplePolygonProblem(out)) r.fail(n, field, *problem);
  return out;
}

ObjectShape parseShape(const Reader& r, const YAML::Node& n, const std::string& where) {
  ObjectShape sh;
  using K = ObjectShape::Kind;
  static const std::map<std::string, K> kKinds = {
      {"rectangle", K::kRectangle}, {"triangle", K::kTriangle}, {"disc", K::kDisc},
      {"polygon", K::kPolygon},     {"box", K::kBox},           {"cylinder", K::kCylinder}};
  const auto kind = r.text(n["shape"], where + ".shape");
  const auto it = kKinds.find(kind);
  if (it == kKinds.end())
    r.fail(n["shape"], where + ".shape", "rectangle, triangle, disc, polygon, box or cylinder");
  sh.kind = it->second;
  const auto size = n["size_cm"];
  const std::string sf = where + ".size_cm";
  const auto list = [&](std::size_t count, const char* what) {
    if (!size.IsSequence() || size.size() != count) r.fail(size, sf, what);
  };
  if (sh.kind == K::kPolygon) {
    if (size) r.fail(size, sf, "no size_cm for a polygon (its vertices_cm give it)");
    sh.vertices_cm = parsePolygon(r, n["vertices_cm"], where + ".vertices_cm");
  } else {
    if (n["vertices_cm"])
      r.fail(n["vertices_cm"], where + ".vertices_cm", "vertices only for a polygon");
    if (!size)
      r.fail(n, sf,
             "a size (rectangle: [width, height]; triangle: side; disc: diameter; box: [width, "
             "height, depth]; cylinder: [diameter, height])");
  }
  switch (sh.kind) {
    case K::kRectangle:
      list(2, "[width, height] in cm");
      sh.width_cm = r.positive(size[0], sf + "[0]");
      sh.height_cm = r.positive(size[1], sf + "[1]");
      break;
    case K::kBox:
      list(3, "[width, height, depth] in cm");
      sh.width_cm = r.positive(size[0], sf + "[0]");
      sh.height_cm = r.positive(size[1], sf + "[1]");
      sh.depth_cm = r.positive(size[2], sf + "[2]");
      break;
    case K::kCylinder:
      list(2, "[diameter, height] in cm");
      sh.width_cm = r.positive(size[0], sf + "[0]");
      sh.height_cm = r.positive(size[1], sf + "[1]");
      break;
    case K::kTriangle:
    case K::kDisc:
      sh.width_cm = sh.height_cm = r.positive(size, sf);
      break;
    case K::kPolygon:
      break;
  }
  if (sh.width_cm > 500 || sh.height_cm > 500 || sh.depth_cm > 500)
    r.fail(size, sf, "at most 500 cm");
  if (const auto c = n["colour"]) {
    const std::string cf = where + ".colour";
    static const std::map<std::string, Eigen::Vector3d> kNamed = {
        {"black", {0.04, 0.04, 0.04}}, {"white", {0.95, 0.95, 0.95}}, {"grey", {0.5, 0.5, 0.5}},
        {"red", {0.8, 0.1, 0.1}},      {"green", {0.1, 0.6, 0.15}},   {"blue", {0.1, 0.2, 0.8}},
        {"yellow", {0.9, 0.8, 0.1}}};
    if (c.IsScalar()) {
      const auto it = kNamed.find(c.as<std::string>());
      if (it == kNamed.end())
        r.fail(c, cf, "[r, g, b] in 0..1 or black, white, grey, red, green, blue, yellow");
      sh.rgb = it->second;
    } else {
      sh.rgb = vec3(r, c, cf);
      if (sh.rgb.minCoeff() < 0 || sh.rgb.maxCoeff() > 1) r.fail(c, cf, "[r, g, b] in 0..1");
    }
  }
  return sh;
}

/// An object's yaw_deg, pitch_deg, roll_deg (each optional) or `face: robot`.
ObjectOrientation parseOrientation(const Reader& r, const YAML::Node& n, const std::string& where) {
  ObjectOrientation o;
  const auto angle = [&](const char* key, double& out) {
    if (!n[key]) return;
    out = r.number(n[key], where + "." + key);
    if (std::abs(out) > 360.0) r.fail(n[key], where + "." + key, "-360 to 360 degrees");
  };
  angle("yaw_deg", o.yaw_deg);
  angle("pitch_deg", o.pitch_deg);
  angle("roll_deg", o.roll_deg);
  if (const auto f = n["face"]) {
    if (r.text(f, where + ".face") != "robot") r.fail(f, where + ".face", "robot");
    if (n["yaw_deg"] || n["pitch_deg"])
      r.fail(f, where + ".face", "face: robot or yaw_deg / pitch_deg, not both");
    o.face_robot = true;
  }
  return o;
}

int parseSize(const Reader& r, const YAML::Node& n, const std::string& field, int* h) {
  std::string v = n && n.IsScalar() ? n.as<std::string>() : "";
  if (v.size() > 9) v.clear();  // "4096x4096" at most; longer numbers would overflow %d
  int w = 0;
  char x = 0;
  char extra = 0;
  if (std::sscanf(v.c_str(), "%d%c%d%c", &w, &x, h, &extra) != 3 || x != 'x' ||
      w < robot::kMinCameraSide || *h < robot::kMinCameraSide || w > robot::kMaxCameraSide ||
      *h > robot::kMaxCameraSide)
    r.fail(n, field,
           "WIDTHxHEIGHT, e.g. 640x480 (" + std::to_string(robot::kMinCameraSide) + " to " +
               std::to_string(robot::kMaxCameraSide) + " each)");
  return w;
}

/// lighting: (docs/rendering.md, "Lighting").
void parseLighting(const Reader& r, const YAML::Node& n, Lighting& l) {
  r.keys(n, "lighting", {"scale", "rotate_deg", "tint"});
  if (n["scale"]) l.scale = r.number(n["scale"], "lighting.scale");
  if (n["rotate_deg"]) l.rotate_deg = r.number(n["rotate_deg"], "lighting.rotate_deg");
  if (const auto t = n["tint"]) {
    if (!t.IsSequence() || t.size() != 3) r.fail(t, "lighting.tint", "three factors [r, g, b]");
    for (std::size_t k = 0; k < 3; ++k)
      l.tint[k] = r.number(t[k], "lighting.tint[" + std::to_string(k) + "]");
  }
  if (const auto p = l.check()) r.fail(n[p->field], "lighting." + p->field, p->expected);
}

/// sensors: the cameras' image, rate, quality and sensor model; the audio block.
void parseSensors(const Reader& r, const YAML::Node& n, Scenario& scenario) {
  r.keys(n, "sensors",
         {"image", "frame_rate_hz", "quality", "multisamples", "audio_block_s", "camera"});
  if (const auto c = n["camera"]) {  // the sensor model (docs/rendering.md, "Camera model")
    r.keys(c, "sensors.camera", {"exposure", "read_noise", "shot_noise", "exposure_time_s"});
    auto& m = scenario.robot.camera;
    if (c["exposure"]) m.exposure = r.number(c["exposure"], "sensors.camera.exposure");
    if (c["read_noise"]) m.read_noise = r.number(c["read_noise"], "sensors.camera.read_noise");
    if (c["shot_noise"]) m.shot_noise = r.number(c["shot_noise"], "sensors.camera.shot_noise");
    if (c["exposure_time_s"])
      m.exposure_time_s = r.number(c["exposure_time_s"], "sensors.camera.exposure_time_s");
    if (const auto p = m.check()) r.fail(c[p->field], "sensors.camera." + p->field, p->expected);
  }
  if (n["image"])
    scenario.robot.image_width =
        parseSize(r, n["image"], "sensors.image", &scenario.robot.image_height);
  if (n["frame_rate_hz"])
    scenario.frame_rate_hz = r.number(n["frame_rate_hz"], "sensors.frame_rate_hz");
  if (!(scenario.frame_rate_hz >= robot::kMinFrameRateHz &&
        scenario.frame_rate_hz <= robot::kMaxFrameRateHz))
    r.fail(n["frame_rate_hz"], "sensors.frame_rate_hz", "0.5 to 60 Hz");
  if (n["audio_block_s"]) {
    scenario.audio_block_s = r.positive(n["audio_block_s"], "sensors.audio_block_s");
    if (scenario.audio_block_s > 0.1 || scenario.audio_block_s < 0.001)
      r.fail(n["audio_block_s"], "sensors.audio_block_s",
             "0.001 to 0.1 s (at least the physics time step)");
  }
  if (n["quality"]) {
    const auto q = r.text(n["quality"], "sensors.quality");
    if (q == "best") {
      scenario.robot.quality = RenderQuality::best();
    } else if (q != "fast") {
      r.fail(n["quality"], "sensors.quality", "fast or best");
    }
  }
  if (n["multisamples"]) {  // anti-aliasing, as a camera's optics blur a hard edge
    const double m = r.number(n["multisamples"], "sensors.multisamples");
    if (m < 0 || m > 16 || m != std::floor(m))
      r.fail(n["multisamples"], "sensors.multisamples", "an integer 0 to 16");
    scenario.robot.quality.multisamples = static_cast<int>(m);
  }
}

/// audio: the propagator's settings (noise, head, room, speed of sound).
void parseAudio(const Reader& r, const YAML::Node& n, AcousticConfig& a) {
  r.keys(n, "audio",
         {"self_noise_dbfs", "motor_noise", "head", "room_order", "room", "speed_of_sound"});
  if (n["self_noise_dbfs"])
    a.self_noise_dbfs = r.number(n["self_noise_dbfs"], "audio.self_noise_dbfs");
  if (n["motor_noise"]) a.motors.enabled = r.boolean(n["motor_noise"], "audio.motor_noise");
  if (n["head"]) {
    const auto h = r.text(n["head"], "audio.head");
    if (h != "sphere" && h != "none") r.fail(n["head"], "audio.head", "sphere or none");
    a.head = h == "sphere" ? HeadModel::kSphere : HeadModel::kNone;
  }
  if (n["room_order"]) {
    const double o = r.number(n["room_order"], "audio.room_order");
    if (o < 0 || o > 6 || o != std::floor(o))
      r.fail(n["room_order"], "audio.room_order", "an integer 0 to 6");
    a.room.enabled = o > 0;
    a.room.max_order = static_cast<int>(o);
  }
  if (n["room"]) {
    if (n["room_order"])
      r.fail(n["room_order"], "audio.room_order",
             "no room_order beside room: (room.max_order sets the order)");
    a.room = parseRoom(r, n["room"]);
  }
  if (n["speed_of_sound"])
    a.speed_of_sound = r.positive(n["speed_of_sound"], "audio.speed_of_sound");
}

/// objects: a mapping of names to {body | shape, position_cm, sound}.
void parseObjects(const Reader& r, const YAML::Node& root, Scenario& scenario) {
  const auto objects = root["objects"];
  if (!objects || !objects.IsMap() || objects.size() == 0)
    r.fail(objects ? objects : root, "objects",
           "a mapping of object names to {body, position_cm, sound}");
  for (const auto& kv : objects) {
    ScenarioObject o;
    o.name = kv.first.as<std::string>();
    const std::string where = "objects." + o.name;
    r.keys(kv.second, where,
           {"body", "position_cm", "sound", "shape", "size_cm", "colour", "vertices_cm", "yaw_deg",
            "pitch_deg", "roll_deg", "face"});
    if (o.name == "any")
      r.fail(kv.first, where, "another name (`any` stands for any focus in expect.focus_sequence)");
    o.body = kv.second["body"] ? r.text(kv.second["body"], where + ".body") : o.name;
    if (kv.second["shape"]) {
      if (kv.second["body"])
        r.fail(kv.second["body"], where + ".body",
               "no body with a shape (the scenario adds the body)");
      o.shape = parseShape(r, kv.second, where);
    } else if (kv.second["size_cm"] || kv.second["colour"] || kv.second["vertices_cm"]) {
      const auto& x = kv.second["size_cm"]  ? kv.second["size_cm"]
                      : kv.second["colour"] ? kv.second["colour"]
                                            : kv.second["vertices_cm"];
      r.fail(x, where, "a shape for size_cm, vertices_cm and colour");
    }
    o.position_cm = vec3(r, kv.second["position_cm"], where + ".position_cm");
    o.orientation = parseOrientation(r, kv.second, where);
    if (kv.second["sound"]) {
      const YAML::Node sound = kv.second["sound"];
      o.sound = parseSound(r, sound, where + ".sound", o.name, o.body);
      if (sound.IsMap() && sound["directivity"])
        o.sound->directivity =
            parseDirectivity(r, sound["directivity"], where + ".sound.directivity", o.position_cm);
    }
    scenario.objects.push_back(o);
  }
}

/// teacher: answers given in advance, by pitch, by shape or by corner count.
void parseTeacher(const Reader& r, const YAML::Node& n, Scenario& scenario) {
  if (!n.IsSequence()) r.fail(n, "teacher", "a list of answers {sound_hz|corners|shape, name}");
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string where = "teacher[" + std::to_string(i) + "]";
    r.keys(n[i], where, {"sound_hz", "corners", "shape", "name"});
    TeacherAnswer a;
    a.name = r.text(n[i]["name"], where + ".name");
    const int given =
        (n[i]["sound_hz"] ? 1 : 0) + (n[i]["corners"] ? 1 : 0) + (n[i]["shape"] ? 1 : 0);
    if (given != 1) r.fail(n[i], where, "one of sound_hz, corners or shape");
    if (n[i]["sound_hz"]) {
      a.kind = TeacherAnswer::Kind::kSound;
      a.f0_hz = r.positive(n[i]["sound_hz"], where + ".sound_hz", kMaxF0Hz, "Hz");
    } else if (n[i]["corners"]) {
      a.kind = TeacherAnswer::Kind::kShape;
      a.corners = r.integer(n[i]["corners"], where + ".corners", 3, 1000);
    } else {
      a.kind = TeacherAnswer::Kind::kShape;
      a.shape = parsePolygon(r, n[i]["shape"], where + ".shape");
      a.corners = static_cast<int>(a.shape.size());
    }
    scenario.teacher.push_back(a);
  }
}

/// robot: the robot at t = 0: joint positions and first servo targets (degrees, by the joint
/// names of models/sig.xml) and the cameras' zoom.
void parseStartPose(const Reader& r, const YAML::Node& n, RobotStartPose& pose) {
  r.keys(n, "robot", {"joints_deg", "targets_deg", "zoom"});
  const auto joints = [&](const char* key, std::vector<std::pair<robot::Joint, double>>& out) {
    const auto m = n[key];
    if (!m) return;
    const std::string f = std::string("robot.") + key;
    if (!m.IsMap()) r.fail(m, f, "a mapping of joint names to degrees, e.g. {body_yaw: 30}");
    for (const auto& kv : m) {
      const auto name = kv.first.as<std::string>();
      const auto joint = robot::jointFromName(name);
      if (!joint)
        r.fail(kv.first, f + "." + name,
               "a joint of models/sig.xml: body_yaw, neck_pan, neck_tilt, neck_roll, "
               "cam_left_pan, cam_left_tilt, cam_right_pan, cam_right_tilt");
      const double deg = r.number(kv.second, f + "." + name);
      if (std::abs(deg) > 180.0) r.fail(kv.second, f + "." + name, "-180 to 180 degrees");
      out.emplace_back(*joint, robot::degToRad(deg));
    }
  };
  joints("joints_deg", pose.joints_rad);
  joints("targets_deg", pose.targets_rad);
  if (n["zoom"]) {
    const double z = r.number(n["zoom"], "robot.zoom");
    if (!(z >= 1.0 && z <= 10.0)) r.fail(n["zoom"], "robot.zoom", "a zoom factor 1 (wide) to 10");
    pose.zoom = z;
  }
}

/// expect: what `avsa run` checks.
void parseExpectations(const Reader& r, const YAML::Node& n, Scenario& scenario) {
  r.keys(n, "expect",
         {"focus_sequence", "audio_error_deg", "vision_error_cm", "focus_changes", "objects", "map",
          "teacher_questions", "min_margin"});
  if (const auto f = n["focus_sequence"]) {
    if (!f.IsSequence()) r.fail(f, "expect.focus_sequence", "a list of object names");
    for (std::size_t i = 0; i < f.size(); ++i) {
      const std::string field = "expect.focus_sequence[" + std::to_string(i) + "]";
      const auto name = r.text(f[i], field);
      // "sound N": the robot's name for the Nth sound without pitch from where its map had
      // no object (docs/attention.md).
      const bool unnamed_sound = name.rfind("sound ", 0) == 0 && name.size() > 6 &&
                                 name.find_first_not_of("0123456789", 6) == std::string::npos &&
                                 name[6] != '0';
      if (scenario.object(name) == nullptr && !unnamed_sound && name != "any")
        r.fail(f[i], field, "the name of an object of `objects`, `sound N` or `any`");
      scenario.expect.focus_sequence.push_back(name);
    }
    const auto keys = scenario.keys().size();
    if (keys != scenario.expect.focus_sequence.size())
      r.fail(f, "expect.focus_sequence",
             "one name per `key` of the timeline (" + std::to_string(keys) + ")");
  }
  if (n["audio_error_deg"])
    scenario.expect.audio_error_deg = r.positive(n["audio_error_deg"], "expect.audio_error_deg");
  if (n["vision_error_cm"])
    scenario.expect.vision_error_cm = r.positive(n["vision_error_cm"], "expect.vision_error_cm");
  if (n["focus_changes"]) {
    const double c = r.number(n["focus_changes"], "expect.focus_changes");
    if (c < 0 || c > 10000 || c != std::floor(c))
      r.fail(n["focus_changes"], "expect.focus_changes", "an integer 0 to 10000");
    scenario.expect.focus_changes = static_cast<int>(c);
  }
  const auto object = [&](const YAML::Node& x, const std::string& field) {
    const auto name = r.text(x, field);
    if (scenario.object(name) == nullptr) r.fail(x, field, "the name of an object of `objects`");
    return name;
  };
  const auto bounds = n["objects"];
  if (bounds && !bounds.IsMap())
    r.fail(bounds, "expect.objects", "a mapping of object names to their bounds");
  for (const auto& kv : bounds ? bounds : YAML::Node(YAML::NodeType::Map)) {
    const std::string name = object(kv.first, "expect.objects");
    const std::string f = "expect.objects." + name;
    r.keys(kv.second, f, {"audio_error_deg", "vision_error_cm"});
    ObjectBounds b;
    if (kv.second["audio_error_deg"])
      b.audio_error_deg = r.positive(kv.second["audio_error_deg"], f + ".audio_error_deg");
    if (kv.second["vision_error_cm"])
      b.vision_error_cm = r.positive(kv.second["vision_error_cm"], f + ".vision_error_cm");
    scenario.expect.objects[name] = b;
  }
  if (const auto m = n["map"]) {
    if (!m.IsSequence())
      r.fail(m, "expect.map", "a list of {key, present, absent, with_depth, without_depth}");
    std::vector<std::string> labels;
    for (const auto* k : scenario.keys()) labels.push_back(k->key);
    for (std::size_t i = 0; i < m.size(); ++i) {
      const std::string f = "expect.map[" + std::to_string(i) + "]";
      r.keys(m[i], f, {"key", "present", "absent", "with_depth", "without_depth"});
      MapExpectation e;
      e.line = m[i].Mark().line + 1;
      e.key = r.text(m[i]["key"], f + ".key");
      if (std::find(labels.begin(), labels.end(), e.key) == labels.end())
        r.fail(m[i]["key"], f + ".key", "the label of a `key` of the timeline");
      const auto names = [&](const char* list, std::vector<std::string>& out) {
        const auto x = m[i][list];
        if (!x) return;
        const std::string lf = f + "." + list;
        if (!x.IsSequence()) r.fail(x, lf, "a list of object names");
        for (std::size_t j = 0; j < x.size(); ++j)
          out.push_back(object(x[j], lf + "[" + std::to_string(j) + "]"));
      };
      names("present", e.present);
      names("absent", e.absent);
      names("with_depth", e.with_depth);
      names("without_depth", e.without_depth);
      scenario.expect.map.push_back(e);
    }
  }
  if (n["teacher_questions"])
    scenario.expect.teacher_questions =
        r.integer(n["teacher_questions"], "expect.teacher_questions", 0, 10000);
  if (n["min_margin"]) {
    const double m = r.number(n["min_margin"], "expect.min_margin");
    if (!(m >= 0.0 && m <= 1.0))
      r.fail(n["min_margin"], "expect.min_margin", "0 to 1 (attention value)");
    scenario.expect.min_margin = m;
  }
}

}  // namespace

ScenarioOverride ScenarioOverride::parse(const std::string& spec) {
  const auto eq = spec.find('=');
  ScenarioOverride o;
  if (eq != std::string::npos) {
    o.path = spec.substr(0, eq);
    o.value = spec.substr(eq + 1);
  }
  const bool empty_segment = o.path.empty() || o.path.front() == '.' || o.path.back() == '.' ||
                             o.path.find("..") != std::string::npos;
  if (eq == std::string::npos || empty_segment)
    throw Error("--set '" + spec +
                "': expected PATH=VALUE with a dotted field path, e.g. "
                "objects.flute.position_cm=[-100,-39,183] or timeline.3.wait=2");
  return o;
}

void applyOverride(const fs::path& file, YAML::Node& root, const ScenarioOverride& o) {
  const auto bad = [&](const std::string& why) {
    throw Error(file.string() + ": --set " + o.path + "=" + o.value + ": " + why);
  };
  YAML::Node value;
  try {
    value = YAML::Load(o.value);
  } catch (const YAML::Exception& e) {
    bad("the value is not valid YAML (" + e.msg + ")");
  }
  std::vector<std::string> segments;
  for (std::size_t start = 0;;) {
    const auto dot = o.path.find('.', start);
    segments.push_back(o.path.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  // yaml-cpp nodes are references: reset() moves the cursor, `=` would overwrite the value.
  YAML::Node cur;
  cur.reset(root);
  std::string where;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const std::string& seg = segments[i];
    const bool last = i + 1 == segments.size();
    const std::string here = where.empty() ? seg : where + "." + seg;
    if (cur.IsNull()) cur = YAML::Node(YAML::NodeType::Map);
    if (cur.IsSequence()) {
      std::size_t index = 0;
      const auto [ptr, ec] = std::from_chars(seg.data(), seg.data() + seg.size(), index);
      if (ec != std::errc() || ptr != seg.data() + seg.size() || index > cur.size() ||
          (index == cur.size() && !last))
        bad((where.empty() ? std::string("the file") : where) + " is a list of " +
            std::to_string(cur.size()) + " entries: expected an index 0 to " +
            std::to_string(cur.size()) + " (the last appends)");
      if (index == cur.size()) {
        cur.push_back(value);
        return;
      }
      if (last) {
        cur[index] = value;
        return;
      }
      YAML::Node next = cur[index];
      cur.reset(next);
    } else if (cur.IsMap()) {
      if (last) {
        cur[seg] = value;
        return;
      }
      if (!cur[seg].IsDefined() || cur[seg].IsNull()) cur[seg] = YAML::Node(YAML::NodeType::Map);
      YAML::Node next = cur[seg];
      cur.reset(next);
    } else {
      bad(where + " is a single value, not a mapping or a list (no field " + here + ")");
    }
    where = here;
  }
}

Scenario Scenario::load(const fs::path& file, std::span<const ScenarioOverride> overrides) {
  const Reader r(file, overrideOrigin(overrides));
  YAML::Node root = yaml::load(file, "scenario file");
  if (!overrides.empty() && !root.IsMap()) r.fail(root, "scenario", "a mapping");
  for (const auto& o : overrides) applyOverride(file, root, o);
  r.keys(root, "scenario",
         {"name", "model", "seed", "sensors", "lighting", "audio", "knowledge", "teacher",
          "objects", "timeline", "expect", "robot", "processing"});
  Scenario scenario;
  scenario.file = file;
  scenario.name = root["name"] ? r.text(root["name"], "name") : file.stem().string();
  scenario.model = r.text(root["model"], "model");
  if (scenario.model.is_relative()) scenario.model = file.parent_path() / scenario.model;
  std::error_code ec;  // a name the filesystem rejects (too long, ...) is a missing file
  if (!fs::is_regular_file(scenario.model, ec))
    r.fail(root["model"], "model", "an existing MJCF file: " + scenario.model.string());
  if (root["seed"]) scenario.seed = r.seed(root["seed"], "seed");
  scenario.robot.acoustics.seed = scenario.seed;
  scenario.robot.camera_seed = scenario.seed;
  if (const auto n = root["processing"]) {
    const auto p = r.text(n, "processing");
    if (p != "events" && p != "every_frame") r.fail(n, "processing", "events or every_frame");
    scenario.every_frame = p == "every_frame";
  }
  if (const auto n = root["lighting"]) parseLighting(r, n, scenario.robot.lighting);
  if (const auto n = root["sensors"]) parseSensors(r, n, scenario);
  if (const auto n = root["audio"]) parseAudio(r, n, scenario.robot.acoustics);
  if (root["knowledge"]) {
    scenario.knowledge = r.text(root["knowledge"], "knowledge");
    if (scenario.knowledge.is_relative())
      scenario.knowledge = file.parent_path() / scenario.knowledge;
    if (!fs::is_regular_file(scenario.knowledge, ec))
      r.fail(root["knowledge"], "knowledge",
             "an existing knowledge file: " + scenario.knowledge.string());
  }
  parseObjects(r, root, scenario);
  if (const auto n = root["teacher"]) parseTeacher(r, n, scenario);
  scenario.timeline = parseTimeline(r, root, scenario);
  if (const auto n = root["robot"]) parseStartPose(r, n, scenario.start_pose);
  if (const auto n = root["expect"]) parseExpectations(r, n, scenario);
  return scenario;
}

std::vector<const ScenarioAction*> Scenario::keys() const {
  std::vector<const ScenarioAction*> out;
  const auto collect = [&out](const std::vector<ScenarioAction>& actions,
                              const auto& self) -> void {
    for (const auto& a : actions) {
      if (a.kind == ScenarioAction::Kind::kKey) out.push_back(&a);
      for (const auto& b : a.branches) self(b, self);
    }
  };
  collect(timeline, collect);
  return out;
}

const ScenarioObject* Scenario::object(const std::string& name) const {
  const auto it = std::find_if(objects.begin(), objects.end(),
                               [&](const ScenarioObject& o) { return o.name == name; });
  return it == objects.end() ? nullptr : &*it;
}

double Scenario::timelineBoundS() const {
  return timeline.empty() ? 0.0 : timeline.back().latest_end_s;
}

}  // namespace avsa::sim
