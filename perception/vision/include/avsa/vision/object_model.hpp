#pragma once
// Object model files (YAML): a model graph and its match tolerances (docs/vision.md).
#include <filesystem>
#include <vector>

#include "avsa/vision/graph_extraction.hpp"
#include "avsa/vision/stereo.hpp"

namespace avsa::vision {

/// Reads a model file; throws avsa::Error naming the file, line and field on bad input.
ObjectModel loadObjectModel(const std::filesystem::path& file);
/// Every *.yaml model in a directory, sorted by file name.
std::vector<ObjectModel> loadObjectModels(const std::filesystem::path& dir);
/// Writes a model file atomically.
void saveObjectModel(const ObjectModel& model, const std::filesystem::path& file);
/// A model from the graph of a clean image: its largest connected component, vertices at their
/// image positions, straight edges with the contours' lengths.
ObjectModel modelFromGraph(const std::string& name, const AttributedGraph& graph);

}  // namespace avsa::vision
