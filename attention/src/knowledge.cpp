#include "avsa/attention/knowledge.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "avsa/common/atomic_file.hpp"
#include "avsa/common/error.hpp"
#include "avsa/common/yaml_reader.hpp"

namespace avsa::attention {

KnowledgeBase KnowledgeBase::load(const std::filesystem::path& file) {
  const YAML::Node root = yaml::load(file, "knowledge file");
  const yaml::Reader r(file);
  KnowledgeBase kb;
  if (root.IsNull()) return kb;
  if (!root.IsMap()) r.fail(root, "(top level)", "a mapping with sounds, shapes and objects");
  r.onlyKeys(root, "knowledge", {"sounds", "shapes", "objects"});
  for (const char* list : {"sounds", "shapes", "objects"})
    if (root[list] && !root[list].IsNull() && !root[list].IsSequence())
      r.fail(root[list], list, "a list");
  for (std::size_t i = 0; root["sounds"] && i < root["sounds"].size(); ++i) {
    const YAML::Node s = root["sounds"][i];
    const std::string where = "sounds[" + std::to_string(i) + "]";
    if (!s.IsMap()) r.fail(s, where, "a mapping");
    r.onlyKeys(s, where, {"name", "f0_hz", "tolerance", "harmonics"});
    SoundParticle p;
    p.name = r.text(s["name"], where + ".name");
    p.f0_hz = r.number(s["f0_hz"], where + ".f0_hz");
    if (!(p.f0_hz > 0.0 && p.f0_hz <= 20000.0))
      r.fail(s["f0_hz"], where + ".f0_hz", "a frequency > 0 Hz, at most 20000 Hz");
    if (s["tolerance"]) p.tolerance = r.number(s["tolerance"], where + ".tolerance");
    if (!(p.tolerance > 0.0 && p.tolerance < 0.5))
      r.fail(s["tolerance"], where + ".tolerance", "0 < tolerance < 0.5");
    if (s["harmonics"] && !s["harmonics"].IsSequence())
      r.fail(s["harmonics"], where + ".harmonics", "a list of harmonic numbers");
    for (std::size_t h = 0; s["harmonics"] && h < s["harmonics"].size(); ++h) {
      const double n = r.number(s["harmonics"][h], where + ".harmonics");
      if (n < 1 || n > 1000 || n != std::floor(n))
        r.fail(s["harmonics"][h], where + ".harmonics", "whole numbers 1 to 1000");
      p.harmonics.push_back(static_cast<int>(n));
    }
    kb.sounds_.push_back(p);
  }
  for (std::size_t i = 0; root["shapes"] && i < root["shapes"].size(); ++i) {
    const YAML::Node s = root["shapes"][i];
    const std::string where = "shapes[" + std::to_string(i) + "]";
    if (!s.IsMap()) r.fail(s, where, "a mapping");
    r.onlyKeys(s, where, {"name", "vertices", "edges"});
    ShapeModel m;
    m.name = r.text(s["name"], where + ".name");
    if (!s["vertices"] || !s["vertices"].IsSequence() || s["vertices"].size() < 2) {
      r.fail(s["vertices"], where + ".vertices", "a list of at least two [x, y] points");
    }
    for (const auto& v : s["vertices"]) {
      if (!v.IsSequence() || v.size() != 2) r.fail(v, where + ".vertices", "[x, y] points");
      const cv::Point2d p(r.number(v[0], where + ".vertices"), r.number(v[1], where + ".vertices"));
      for (const auto& q : m.vertices)
        if (q == p) r.fail(v, where + ".vertices", "distinct points (this one repeats)");
      m.vertices.push_back(p);
    }
    if (s["edges"] && !s["edges"].IsSequence())
      r.fail(s["edges"], where + ".edges", "a list of [a, b] vertex index pairs");
    for (const auto& e : s["edges"]) {
      if (!e.IsSequence() || e.size() != 2)
        r.fail(e, where + ".edges", "[a, b] vertex index pairs");
      const double a = r.number(e[0], where + ".edges");
      const double b = r.number(e[1], where + ".edges");
      const auto n = static_cast<double>(m.vertices.size());
      if (a < 0 || b < 0 || a >= n || b >= n || a == b || a != std::floor(a) || b != std::floor(b))
        r.fail(e, where + ".edges", "indices of two different vertices");
      m.edges.emplace_back(static_cast<int>(a), static_cast<int>(b));
    }
    kb.shapes_.push_back(m);
  }
  for (std::size_t i = 0; root["objects"] && i < root["objects"].size(); ++i) {
    const YAML::Node o = root["objects"][i];
    const std::string where = "objects[" + std::to_string(i) + "]";
    if (!o.IsMap()) r.fail(o, where, "a mapping");
    r.onlyKeys(o, where, {"name", "shape", "sound"});
    KnownObject k;
    k.name = r.text(o["name"], where + ".name");
    if (o["shape"]) {
      k.shape = r.text(o["shape"], where + ".shape");
      if (kb.shape(k.shape) == nullptr)
        r.fail(o["shape"], where + ".shape", "the name of a shape in shapes");
    }
    if (o["sound"]) {
      k.sound = r.text(o["sound"], where + ".sound");
      if (kb.sound(k.sound) == nullptr)
        r.fail(o["sound"], where + ".sound", "the name of a sound in sounds");
    }
    kb.objects_.push_back(k);
  }
  return kb;
}

void KnowledgeBase::save(const std::filesystem::path& file) const {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "sounds" << YAML::Value << YAML::BeginSeq;
  for (const auto& s : sounds_) {
    out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << s.name << YAML::Key << "f0_hz"
        << YAML::Value << s.f0_hz << YAML::Key << "tolerance" << YAML::Value << s.tolerance
        << YAML::Key << "harmonics" << YAML::Value << YAML::Flow << s.harmonics << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::Key << "shapes" << YAML::Value << YAML::BeginSeq;
  for (const auto& m : shapes_) {
    out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << m.name << YAML::Key << "vertices"
        << YAML::Value << YAML::BeginSeq;
    for (const auto& v : m.vertices) out << YAML::Flow << std::vector<double>{v.x, v.y};
    out << YAML::EndSeq << YAML::Key << "edges" << YAML::Value << YAML::BeginSeq;
    for (const auto& e : m.edges) out << YAML::Flow << std::vector<int>{e.first, e.second};
    out << YAML::EndSeq << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::Key << "objects" << YAML::Value << YAML::BeginSeq;
  for (const auto& o : objects_) {
    out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << o.name;
    if (!o.shape.empty()) out << YAML::Key << "shape" << YAML::Value << o.shape;
    if (!o.sound.empty()) out << YAML::Key << "sound" << YAML::Value << o.sound;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  // yaml-cpp writes doubles with full precision, so a saved file loads back identical.
  writeFileAtomically(file, std::string(out.c_str()) + "\n");
}

const SoundParticle* KnowledgeBase::matchSound(double f0) const {
  const SoundParticle* best = nullptr;
  double best_d = 1e300;
  for (const auto& s : sounds_) {
    const double d = std::abs(f0 - s.f0_hz) / s.f0_hz;
    if (d <= s.tolerance && d < best_d) {
      best = &s;
      best_d = d;
    }
  }
  return best;
}

const ShapeModel* KnowledgeBase::shape(const std::string& name) const {
  const auto it = std::find_if(shapes_.begin(), shapes_.end(),
                               [&](const ShapeModel& m) { return m.name == name; });
  return it == shapes_.end() ? nullptr : &*it;
}
const SoundParticle* KnowledgeBase::sound(const std::string& name) const {
  const auto it = std::find_if(sounds_.begin(), sounds_.end(),
                               [&](const SoundParticle& s) { return s.name == name; });
  return it == sounds_.end() ? nullptr : &*it;
}
const KnownObject* KnowledgeBase::object(const std::string& name) const {
  const auto it = std::find_if(objects_.begin(), objects_.end(),
                               [&](const KnownObject& o) { return o.name == name; });
  return it == objects_.end() ? nullptr : &*it;
}
const KnownObject* KnowledgeBase::objectWithSound(const std::string& sound) const {
  const auto it = std::find_if(objects_.begin(), objects_.end(),
                               [&](const KnownObject& o) { return o.sound == sound; });
  return it == objects_.end() ? nullptr : &*it;
}
const KnownObject* KnowledgeBase::objectWithShape(const std::string& shape) const {
  const auto it = std::find_if(objects_.begin(), objects_.end(),
                               [&](const KnownObject& o) { return o.shape == shape; });
  return it == objects_.end() ? nullptr : &*it;
}

KnownObject& KnowledgeBase::objectNamed(const std::string& name) {
  auto it = std::find_if(objects_.begin(), objects_.end(),
                         [&](const KnownObject& o) { return o.name == name; });
  if (it != objects_.end()) return *it;
  objects_.push_back({name, "", ""});
  return objects_.back();
}

void KnowledgeBase::addSound(const std::string& object, SoundParticle particle) {
  if (particle.name.empty()) particle.name = object + "_sound";
  sounds_.push_back(particle);
  objectNamed(object).sound = particle.name;
}

void KnowledgeBase::addShape(const std::string& object, ShapeModel shape) {
  if (shape.name.empty()) shape.name = object + "_shape";
  shapes_.push_back(shape);
  objectNamed(object).shape = shape.name;
}

}  // namespace avsa::attention
