#pragma once
// The knowledge base T = S u O of Sect. 8.1: sound particles, visible objects (shape models)
// and the associations between them; loaded from and saved to YAML (docs/knowledge-format.md).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace avsa::attention {

/// A sound particle s_i: a harmonic pitch with a tolerance.
struct SoundParticle {
  std::string name;
  double f0_hz = 0.0;
  double tolerance = 0.03;     ///< relative: matches f0 within f0 x tolerance
  std::vector<int> harmonics;  ///< harmonic numbers seen when it was learned (structure)
};

/// A visible object's form o_j: a model graph, here its corners (model units, any scale) and
/// the edges between them, as the graph extraction of the vision issue produces it.
struct ShapeModel {
  std::string name;
  std::vector<cv::Point2d> vertices;
  std::vector<std::pair<int, int>> edges;
};

/// A known thing: a name with its shape and its sound (either may be absent).
struct KnownObject {
  std::string name;
  std::string shape;  ///< ShapeModel name, empty if never seen
  std::string sound;  ///< SoundParticle name, empty if never heard
};

class KnowledgeBase {
 public:
  /// Reads a YAML file; throws avsa::Error naming the file, line and field on bad input.
  static KnowledgeBase load(const std::filesystem::path& file);
  /// Writes the YAML file atomically.
  void save(const std::filesystem::path& file) const;

  [[nodiscard]] const SoundParticle* matchSound(double f0_hz) const;
  [[nodiscard]] const ShapeModel* shape(const std::string& name) const;
  [[nodiscard]] const SoundParticle* sound(const std::string& name) const;
  [[nodiscard]] const KnownObject* objectWithSound(const std::string& sound) const;
  [[nodiscard]] const KnownObject* objectWithShape(const std::string& shape) const;
  [[nodiscard]] const KnownObject* object(const std::string& name) const;

  /// "Add new knowledge": a sound or shape of the object `name` (created if new).
  void addSound(const std::string& object, SoundParticle particle);
  void addShape(const std::string& object, ShapeModel shape);

  [[nodiscard]] const std::vector<SoundParticle>& sounds() const { return sounds_; }
  [[nodiscard]] const std::vector<ShapeModel>& shapes() const { return shapes_; }
  [[nodiscard]] const std::vector<KnownObject>& objects() const { return objects_; }
  bool operator==(const KnowledgeBase&) const = default;

 private:
  KnownObject& objectNamed(const std::string& name);
  std::vector<SoundParticle> sounds_;
  std::vector<ShapeModel> shapes_;
  std::vector<KnownObject> objects_;
};

inline bool operator==(const SoundParticle& a, const SoundParticle& b) {
  return a.name == b.name && a.f0_hz == b.f0_hz && a.tolerance == b.tolerance &&
         a.harmonics == b.harmonics;
}
inline bool operator==(const ShapeModel& a, const ShapeModel& b) {
  return a.name == b.name && a.vertices == b.vertices && a.edges == b.edges;
}
inline bool operator==(const KnownObject& a, const KnownObject& b) {
  return a.name == b.name && a.shape == b.shape && a.sound == b.sound;
}

}  // namespace avsa::attention
