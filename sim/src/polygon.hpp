#pragma once
// Simple polygons in a plane, for the scenario's `shape: polygon` (private to avsa_sim): the
// checks a corner list must pass and its triangles, for the plate's mesh.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace avsa::sim {

/// Twice the signed area (positive counter-clockwise).
double twiceSignedArea(const std::vector<Eigen::Vector2d>& poly);
/// Why `poly` is not a simple polygon of positive area (a repeated corner, crossing sides, no
/// area), or nothing.
std::optional<std::string> simplePolygonProblem(const std::vector<Eigen::Vector2d>& poly);
/// Triangles (corner indices, counter-clockwise) covering a simple polygon, by ear clipping.
std::vector<std::array<int, 3>> triangulate(const std::vector<Eigen::Vector2d>& poly);

}  // namespace avsa::sim
