#pragma once
// The scene a scenario runs in (docs/scenario-format.md, "shape").
#include <filesystem>
#include <string>

#include "avsa/sim/scenario.hpp"

namespace avsa::sim {

/// The scene a scenario runs in: its model file, or, when objects have shapes, a generated copy
/// (the model's folder copied to a temporary folder, so that its includes resolve, and the
/// objects' bodies appended) that is removed with this object. Load the World while it lives.
class SceneModel {
 public:
  explicit SceneModel(const Scenario& scenario);
  ~SceneModel();
  SceneModel(const SceneModel&) = delete;
  SceneModel& operator=(const SceneModel&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  /// The MJCF text added for the objects with shapes (empty when there are none).
  static std::string generatedBodies(const Scenario& scenario);

 private:
  std::filesystem::path dir_;  ///< temporary folder, empty when the model is used as it is
  std::filesystem::path path_;
};

}  // namespace avsa::sim
