#include "avsa/vision/object_model.hpp"

#include <algorithm>
#include <numeric>
#include <set>

#include "avsa/common/atomic_file.hpp"
#include "avsa/common/error.hpp"
#include "avsa/common/yaml_reader.hpp"

namespace avsa::vision {

ObjectModel loadObjectModel(const std::filesystem::path& file) {
  const YAML::Node root = yaml::load(file, "model file");
  const yaml::Reader r(file);
  if (!root.IsMap()) r.fail(root, "(top level)", "a mapping with name, vertices, edges");
  const std::set<std::string> keys = {"name", "vertices", "edges", "tolerances"};
  for (const auto& kv : root) {
    if (keys.count(kv.first.as<std::string>()) == 0)
      r.fail(kv.first, kv.first.as<std::string>(),
             "a known key (name, vertices, edges, tolerances)");
  }
  ObjectModel m;
  m.name = r.text(root["name"], "name");
  std::vector<cv::Point2d> pts;
  if (!root["vertices"] || !root["vertices"].IsSequence() || root["vertices"].size() < 2) {
    r.fail(root["vertices"], "vertices", "a list of at least two [x, y] points");
  }
  for (const auto& v : root["vertices"]) {
    if (!v.IsSequence() || v.size() != 2) r.fail(v, "vertices", "[x, y] points");
    const cv::Point2d p(r.number(v[0], "vertices"), r.number(v[1], "vertices"));
    if (std::find(pts.begin(), pts.end(), p) != pts.end())
      r.fail(v, "vertices", "distinct points (this one repeats)");
    pts.push_back(p);
  }
  std::vector<std::pair<int, int>> edges;
  if (!root["edges"] || !root["edges"].IsSequence() || root["edges"].size() == 0)
    r.fail(root["edges"], "edges", "a list of [a, b] vertex index pairs");
  for (const auto& e : root["edges"]) {
    if (!e.IsSequence() || e.size() != 2) r.fail(e, "edges", "[a, b] vertex index pairs");
    const double a = r.number(e[0], "edges");
    const double b = r.number(e[1], "edges");
    const auto n = static_cast<double>(pts.size());
    if (a < 0 || b < 0 || a >= n || b >= n || a == b || a != std::floor(a) || b != std::floor(b)) {
      r.fail(e, "edges",
             "indices of two different vertices (0.." + std::to_string(pts.size() - 1) + ")");
    }
    edges.emplace_back(static_cast<int>(a), static_cast<int>(b));
  }
  m.graph = AttributedGraph::fromPolygonEdges(pts, edges);
  if (const auto t = root["tolerances"]) {
    if (!t.IsMap()) r.fail(t, "tolerances", "a mapping");
    for (const auto& kv : t) {
      const auto k = kv.first.as<std::string>();
      const double v = r.number(kv.second, "tolerances." + k);
      if (!(v >= 0.0)) r.fail(kv.second, "tolerances." + k, "a non-negative number");
      if (k == "angle_deg")
        m.tolerances.angle_deg = v;
      else if (k == "average_angle_deg")
        m.tolerances.average_angle_deg = v;
      else if (k == "ratio")
        m.tolerances.ratio = v;
      else if (k == "average_ratio")
        m.tolerances.average_ratio = v;
      else if (k == "max_missing_cost")
        m.tolerances.max_missing_cost = v;
      else
        r.fail(kv.first, "tolerances." + k,
               "angle_deg, average_angle_deg, ratio, average_ratio or max_missing_cost");
    }
    if (m.tolerances.ratio < 1.0) r.fail(t["ratio"], "tolerances.ratio", "a ratio >= 1");
  }
  return m;
}

std::vector<ObjectModel> loadObjectModels(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw Error(dir.string() + ": not a directory of model files");
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() == ".yaml" || e.path().extension() == ".yml")
      files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  std::vector<ObjectModel> out;
  for (const auto& f : files) out.push_back(loadObjectModel(f));
  if (out.empty()) throw Error(dir.string() + ": no *.yaml model files");
  return out;
}

void saveObjectModel(const ObjectModel& m, const std::filesystem::path& file) {
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << m.name;
  out << YAML::Key << "vertices" << YAML::Value << YAML::BeginSeq;
  for (const auto& v : m.graph.vertices)
    out << YAML::Flow << std::vector<double>{v.position.x, v.position.y};
  out << YAML::EndSeq << YAML::Key << "edges" << YAML::Value << YAML::BeginSeq;
  for (const auto& e : m.graph.edges) out << YAML::Flow << std::vector<int>{e.a, e.b};
  out << YAML::EndSeq << YAML::Key << "tolerances" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "angle_deg" << YAML::Value << m.tolerances.angle_deg;
  out << YAML::Key << "average_angle_deg" << YAML::Value << m.tolerances.average_angle_deg;
  out << YAML::Key << "ratio" << YAML::Value << m.tolerances.ratio;
  out << YAML::Key << "average_ratio" << YAML::Value << m.tolerances.average_ratio;
  out << YAML::Key << "max_missing_cost" << YAML::Value << m.tolerances.max_missing_cost;
  out << YAML::EndMap << YAML::EndMap;
  writeFileAtomically(file, std::string(out.c_str()) + "\n");
}

ObjectModel modelFromGraph(const std::string& name, const AttributedGraph& g) {
  // Largest connected component.
  const int n = static_cast<int>(g.vertices.size());
  std::vector<int> comp(static_cast<std::size_t>(n), -1);
  int best = -1;
  int best_size = 0;
  for (int s = 0, c = 0; s < n; ++s) {
    if (comp[static_cast<std::size_t>(s)] >= 0) continue;
    std::vector<int> stack = {s};
    comp[static_cast<std::size_t>(s)] = c;
    int size = 0;
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      ++size;
      for (const auto& e : g.edges) {
        for (const int w : {e.a == v ? e.b : -1, e.b == v ? e.a : -1}) {
          if (w >= 0 && comp[static_cast<std::size_t>(w)] < 0) {
            comp[static_cast<std::size_t>(w)] = c;
            stack.push_back(w);
          }
        }
      }
    }
    if (size > best_size) {
      best_size = size;
      best = c;
    }
    ++c;
  }
  std::vector<int> index(static_cast<std::size_t>(n), -1);
  std::vector<cv::Point2d> pts;
  for (int v = 0; v < n; ++v) {
    if (comp[static_cast<std::size_t>(v)] == best) {
      index[static_cast<std::size_t>(v)] = static_cast<int>(pts.size());
      pts.push_back(g.vertices[static_cast<std::size_t>(v)].position);
    }
  }
  ObjectModel m;
  m.name = name;
  std::vector<std::pair<int, int>> edges;
  for (const auto& e : g.edges) {
    if (index[static_cast<std::size_t>(e.a)] >= 0 && e.a != e.b) {
      edges.emplace_back(index[static_cast<std::size_t>(e.a)],
                         index[static_cast<std::size_t>(e.b)]);
    }
  }
  if (pts.size() < 2 || edges.empty())
    throw Error("shape learn: the image holds no graph with two vertices and an edge");
  m.graph = AttributedGraph::fromPolygonEdges(pts, edges);
  return m;
}

}  // namespace avsa::vision
