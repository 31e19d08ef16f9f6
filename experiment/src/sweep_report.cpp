// A sweep's results: results.csv (one row per job) and report.html (pass rate and error
// distributions per parameter value, a heat map for two parameters), plots as inline SVG.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "avsa/common/atomic_file.hpp"
#include "avsa/common/error.hpp"
#include "avsa/experiment/sweep.hpp"

namespace avsa::experiment::sweep {
namespace {

using ojson = nlohmann::ordered_json;

struct Row {
  std::string id;
  std::string scenario;  ///< the scenario file's stem
  std::string seed;
  std::vector<ojson> values;  ///< per column of the report, null where the job has none
  JobState state;
  bool has_result = false;  ///< a summary.json
  std::string focus;
  std::optional<double> audio_err;    ///< max onset direction error, deg
  std::optional<double> audio_still;  ///< mean per-frame error while still, deg
  std::optional<double> vision_err;   ///< max centre error, cm
  std::optional<double> rtf;
  /// Why it did not pass: its failed checks ("name: detail"), or its error line.
  std::string why;
};

std::string fmt(double v, const char* f = "%.3f") {
  char b[64];
  std::snprintf(b, sizeof(b), f, v);
  return b;
}
std::string fmt(const std::optional<double>& v) {
  return v ? fmt(*v) : std::string();
}

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (const char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string html(const std::string& s) {
  std::string o;
  for (const char c : s) {
    switch (c) {
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '&':
        o += "&amp;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

std::string valueText(const nlohmann::ordered_json& v) {
  return v.is_string() ? v.get<std::string>() : v.dump();
}

std::optional<double> number(const nlohmann::json& j, const char* a, const char* b) {
  if (!j.contains(a) || !j[a].contains(b) || !j[a][b].is_number()) return std::nullopt;
  return j[a][b].get<double>();
}

/// Groups of a parameter: category labels in order and each row's category.
struct Groups {
  std::vector<std::string> labels;
  std::vector<int> of_row;
};

Groups group(const std::vector<Row>& rows, std::size_t column) {
  Groups g;
  std::vector<nlohmann::ordered_json> values;
  for (const auto& r : rows) values.push_back(r.values[column]);
  const bool numeric =
      std::all_of(values.begin(), values.end(), [](const auto& v) { return v.is_number(); });
  std::set<double> distinct;
  if (numeric)
    for (const auto& v : values) distinct.insert(v.template get<double>());
  if (numeric && distinct.size() > 12) {  // random draws: eight equal bins
    const double lo = *distinct.begin();
    const double hi = *distinct.rbegin();
    constexpr int kBins = 8;
    for (int b = 0; b < kBins; ++b)
      g.labels.push_back(fmt(lo + (hi - lo) * b / kBins, "%.4g") + "–" +
                         fmt(lo + (hi - lo) * (b + 1) / kBins, "%.4g"));
    for (const auto& v : values)
      g.of_row.push_back(std::min(
          kBins - 1, static_cast<int>((v.template get<double>() - lo) / (hi - lo) * kBins)));
    return g;
  }
  std::vector<nlohmann::ordered_json> order;
  for (const auto& v : values)
    if (std::find(order.begin(), order.end(), v) == order.end()) order.push_back(v);
  if (numeric)
    std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) {
      return a.template get<double>() < b.template get<double>();
    });
  for (const auto& v : order) g.labels.push_back(valueText(v));
  for (const auto& v : values)
    g.of_row.push_back(static_cast<int>(std::find(order.begin(), order.end(), v) - order.begin()));
  return g;
}

constexpr int kW = 560;
constexpr int kH = 260;
constexpr int kLeft = 56;
constexpr int kBottom = 56;
constexpr int kTop = 46;

std::string svgOpen(const std::string& title) {
  return "<svg class=\"plot\" xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(kW) +
         "\" height=\"" + std::to_string(kH) + "\" role=\"img\"><title>" + html(title) +
         "</title>" + "<text class=\"plot-title\" x=\"" + std::to_string(kW / 2) +
         "\" y=\"20\" text-anchor=\"middle\" font-size=\"15\" font-weight=\"bold\">" + html(title) +
         "</text>";
}

/// Axes, y ticks from 0 to ymax and category labels; returns the x centre of each category.
std::vector<double> axes(std::ostringstream& s, const std::vector<std::string>& cats, double ymax,
                         const std::string& ylabel) {
  const double x0 = kLeft;
  const double x1 = kW - 12;
  const double y0 = kH - kBottom;
  const double y1 = kTop;
  s << "<line x1=\"" << x0 << "\" y1=\"" << y0 << "\" x2=\"" << x1 << "\" y2=\"" << y0
    << "\" stroke=\"#333\"/><line x1=\"" << x0 << "\" y1=\"" << y0 << "\" x2=\"" << x0 << "\" y2=\""
    << y1 << "\" stroke=\"#333\"/>";
  for (int t = 0; t <= 4; ++t) {
    const double y = y0 - (y0 - y1) * t / 4.0;
    s << "<line x1=\"" << x0 - 4 << "\" y1=\"" << y << "\" x2=\"" << x1 << "\" y2=\"" << y
      << "\" stroke=\"#ddd\"/><text x=\"" << x0 - 6 << "\" y=\"" << y + 4
      << "\" text-anchor=\"end\" font-size=\"11\">" << fmt(ymax * t / 4.0, "%.3g") << "</text>";
  }
  s << "<text x=\"14\" y=\"" << (y0 + y1) / 2 << "\" font-size=\"11\" transform=\"rotate(-90 14 "
    << (y0 + y1) / 2 << ")\" text-anchor=\"middle\">" << html(ylabel) << "</text>";
  std::vector<double> xs;
  const double step = (x1 - x0) / std::max<std::size_t>(1, cats.size());
  for (std::size_t i = 0; i < cats.size(); ++i) {
    const double x = x0 + step * (i + 0.5);
    xs.push_back(x);
    s << "<text x=\"" << x << "\" y=\"" << y0 + 16 << "\" text-anchor=\"middle\" font-size=\"11\">"
      << html(cats[i].size() > 18 ? cats[i].substr(0, 17) + "…" : cats[i]) << "</text>";
  }
  return xs;
}

std::string barChart(const std::string& title, const std::string& xlabel, const Groups& g,
                     const std::vector<Row>& rows) {
  std::vector<int> n(g.labels.size(), 0);
  std::vector<int> pass(g.labels.size(), 0);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    ++n[g.of_row[i]];
    pass[g.of_row[i]] += rows[i].state.passed ? 1 : 0;
  }
  std::ostringstream s;
  s << svgOpen(title);
  const auto xs = axes(s, g.labels, 1.0, "pass rate");
  const double y0 = kH - kBottom;
  const double bw = std::min(60.0, 0.7 * (kW - 12 - kLeft) / std::max<std::size_t>(1, xs.size()));
  for (std::size_t c = 0; c < xs.size(); ++c) {
    const double rate = n[c] > 0 ? static_cast<double>(pass[c]) / n[c] : 0.0;
    const double h = (y0 - kTop) * rate;
    s << "<rect class=\"bar\" x=\"" << xs[c] - bw / 2 << "\" y=\"" << y0 - h << "\" width=\"" << bw
      << "\" height=\"" << h << "\" fill=\"#2a7ab8\"><title>" << pass[c] << " of " << n[c]
      << " passed</title></rect><text x=\"" << xs[c] << "\" y=\"" << y0 - h - 4
      << "\" text-anchor=\"middle\" font-size=\"10\">" << pass[c] << "/" << n[c] << "</text>";
  }
  s << "<text x=\"" << (kLeft + kW) / 2 << "\" y=\"" << kH - 18
    << "\" text-anchor=\"middle\" font-size=\"12\">" << html(xlabel) << "</text></svg>";
  return s.str();
}

/// Mean, sample standard deviation and range of some values.
struct Stats {
  std::size_t n = 0;
  double mean = 0.0;
  double sd = 0.0;
  double min = 0.0;
  double max = 0.0;
};
Stats stats(const std::vector<double>& v) {
  Stats s;
  s.n = v.size();
  if (v.empty()) return s;
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  for (const double x : v) s.mean += x / static_cast<double>(v.size());
  if (v.size() > 1) {
    double ss = 0.0;
    for (const double x : v) ss += (x - s.mean) * (x - s.mean);
    s.sd = std::sqrt(ss / static_cast<double>(v.size() - 1));
  }
  return s;
}

/// "1.234 ± 0.456 (0.8–2.0)", or "1.234" for one value, or "–" for none.
std::string statsText(const std::vector<double>& v) {
  if (v.empty()) return "–";
  const auto s = stats(v);
  if (s.n == 1) return fmt(s.mean);
  return fmt(s.mean) + " ± " + fmt(s.sd) + " (" + fmt(s.min, "%.3g") + "–" + fmt(s.max, "%.3g") +
         ")";
}

/// The smallest 1, 2 or 5 times a power of ten at or above v (1 for nothing to show).
double niceCeiling(double v) {
  if (!(v > 0)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(v)));
  for (const double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= v) return m * p;
  return 10.0 * p;
}

std::string stripChart(const std::string& title, const std::string& xlabel,
                       const std::string& ylabel, const Groups& g, const std::vector<Row>& rows,
                       std::optional<double> Row::*field) {
  std::vector<std::vector<double>> v(g.labels.size());
  double vmax = 0.0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (const auto x = rows[i].*field) {
      v[g.of_row[i]].push_back(*x);
      vmax = std::max(vmax, *x);
    }
  }
  const double ymax = niceCeiling(vmax * 1.05);
  std::ostringstream s;
  s << svgOpen(title);
  const auto xs = axes(s, g.labels, ymax, ylabel);
  const double y0 = kH - kBottom;
  const auto y = [&](double x) { return y0 - (y0 - kTop) * std::min(1.0, x / ymax); };
  for (std::size_t c = 0; c < xs.size(); ++c) {
    auto sorted = v[c];
    std::sort(sorted.begin(), sorted.end());
    for (std::size_t k = 0; k < v[c].size(); ++k) {
      // Deterministic spread so that equal values stay visible.
      const double dx = (static_cast<double>((k * 7919) % 17) / 16.0 - 0.5) * 24.0;
      s << "<circle class=\"dot\" cx=\"" << xs[c] + dx << "\" cy=\"" << y(v[c][k])
        << "\" r=\"3.5\" fill=\"#d9632b\" fill-opacity=\"0.75\"/>";
    }
    if (!sorted.empty()) {  // the mean as a bar, one standard deviation each side
      const auto st = stats(sorted);
      s << "<line class=\"mean\" x1=\"" << xs[c] - 20 << "\" x2=\"" << xs[c] + 20 << "\" y1=\""
        << y(st.mean) << "\" y2=\"" << y(st.mean)
        << "\" stroke=\"#222\" stroke-width=\"2\"><title>mean " << fmt(st.mean) << ", sd "
        << fmt(st.sd) << " (" << st.n << " jobs)</title></line><line x1=\"" << xs[c] << "\" x2=\""
        << xs[c] << "\" y1=\"" << y(std::max(0.0, st.mean - st.sd)) << "\" y2=\""
        << y(st.mean + st.sd) << "\" stroke=\"#222\" stroke-width=\"1\"/>";
    }
  }
  s << "<text x=\"" << (kLeft + kW) / 2 << "\" y=\"" << kH - 18
    << "\" text-anchor=\"middle\" font-size=\"12\">" << html(xlabel) << "</text></svg>";
  return s.str();
}

std::string heatMap(const std::string& title, const std::string& px, const std::string& py,
                    const Groups& gx, const Groups& gy, const std::vector<Row>& rows) {
  const std::size_t nx = gx.labels.size();
  const std::size_t ny = gy.labels.size();
  std::vector<int> n(nx * ny, 0);
  std::vector<int> pass(nx * ny, 0);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::size_t c = gy.of_row[i] * nx + gx.of_row[i];
    ++n[c];
    pass[c] += rows[i].state.passed ? 1 : 0;
  }
  const int cw = std::max(24, std::min(80, static_cast<int>(440 / std::max<std::size_t>(1, nx))));
  const int ch = std::max(18, std::min(40, static_cast<int>(300 / std::max<std::size_t>(1, ny))));
  const int left = 110;
  const int top = 40;
  const int w = std::max(left + cw * static_cast<int>(nx) + 20,
                         static_cast<int>(8 * title.size()) + 40);  // room for the title
  const int h = top + ch * static_cast<int>(ny) + 60;
  std::ostringstream s;
  s << "<svg class=\"plot heat\" xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w
    << "\" height=\"" << h << "\" role=\"img\"><title>" << html(title)
    << "</title><text class=\"plot-title\" x=\"" << w / 2
    << "\" y=\"20\" text-anchor=\"middle\" font-size=\"15\" font-weight=\"bold\">" << html(title)
    << "</text>";
  for (std::size_t yi = 0; yi < ny; ++yi) {
    for (std::size_t xi = 0; xi < nx; ++xi) {
      const std::size_t c = yi * nx + xi;
      const double rate = n[c] > 0 ? static_cast<double>(pass[c]) / n[c] : -1.0;
      // Red (0) through yellow to green (1); grey where no job fell.
      const std::string fill =
          rate < 0
              ? "#ccc"
              : "rgb(" + std::to_string(static_cast<int>(220 * std::min(1.0, 2 - 2 * rate))) + "," +
                    std::to_string(static_cast<int>(190 * std::min(1.0, 2 * rate))) + ",60)";
      s << "<rect class=\"cell\" x=\"" << left + cw * xi << "\" y=\"" << top + ch * yi
        << "\" width=\"" << cw - 1 << "\" height=\"" << ch - 1 << "\" fill=\"" << fill
        << "\"/><text x=\"" << left + cw * xi + cw / 2 << "\" y=\"" << top + ch * yi + ch / 2 + 4
        << "\" text-anchor=\"middle\" font-size=\"10\">" << pass[c] << "/" << n[c] << "</text>";
    }
    s << "<text x=\"" << left - 6 << "\" y=\"" << top + ch * yi + ch / 2 + 4
      << "\" text-anchor=\"end\" font-size=\"11\">" << html(gy.labels[yi]) << "</text>";
  }
  for (std::size_t xi = 0; xi < nx; ++xi)
    s << "<text x=\"" << left + cw * xi + cw / 2 << "\" y=\"" << top + ch * ny + 16
      << "\" text-anchor=\"middle\" font-size=\"11\">" << html(gx.labels[xi]) << "</text>";
  s << "<text x=\"" << left + cw * nx / 2 << "\" y=\"" << top + ch * ny + 40
    << "\" text-anchor=\"middle\" font-size=\"12\">" << html(px) << "</text><text x=\"14\" y=\""
    << top + ch * ny / 2 << "\" font-size=\"12\" transform=\"rotate(-90 14 " << top + ch * ny / 2
    << ")\" text-anchor=\"middle\">" << html(py) << "</text></svg>";
  return s.str();
}

/// Why a done job did not pass: its failed checks, "name: detail" each.
std::string failedChecks(const nlohmann::json& summary) {
  std::string why;
  if (!summary.contains("checks") || !summary["checks"].is_array()) return why;
  for (const auto& c : summary["checks"]) {
    if (!c.is_object() || c.value("passed", true) || !c.value("evaluated", true)) continue;
    why += (why.empty() ? "" : "; ") + c.value("name", std::string("?")) + ": " +
           c.value("detail", std::string());
  }
  return why;
}

/// A table of groups: one row per value of a parameter (or per combination of them), with the
/// pass rate and each error's mean, spread and range over the group's jobs (its seeds).
std::string aggregateTable(const std::string& caption, const std::string& heading,
                           const std::vector<std::string>& labels, const std::vector<int>& of_row,
                           const std::vector<Row>& rows) {
  struct Acc {
    int n = 0;
    int passed = 0;
    std::set<std::string> seeds;
    std::set<std::string> foci;
    std::vector<double> audio;
    std::vector<double> vision;
  };
  std::vector<Acc> acc(labels.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    auto& a = acc[static_cast<std::size_t>(of_row[i])];
    const auto& r = rows[i];
    ++a.n;
    a.passed += r.state.passed ? 1 : 0;
    a.seeds.insert(r.seed);
    if (r.has_result) a.foci.insert(r.focus);
    if (r.audio_err) a.audio.push_back(*r.audio_err);
    if (r.vision_err) a.vision.push_back(*r.vision_err);
  }
  std::ostringstream h;
  h << "<table class=\"aggregate\"><caption>" << html(caption) << "</caption><tr><th>"
    << html(heading)
    << "</th><th>jobs</th><th>seeds</th><th>passed</th><th>pass rate</th><th>audio err (deg): "
       "mean ± sd (range)</th><th>vision err (cm): mean ± sd (range)</th><th>focus "
       "sequences</th></tr>";
  for (std::size_t g = 0; g < labels.size(); ++g) {
    const auto& a = acc[g];
    if (a.n == 0) continue;
    h << "<tr><td>" << html(labels[g]) << "</td><td>" << a.n << "</td><td>" << a.seeds.size()
      << "</td><td>" << a.passed << "</td><td>" << fmt(100.0 * a.passed / std::max(1, a.n), "%.0f")
      << " %</td><td>" << statsText(a.audio) << "</td><td>" << statsText(a.vision) << "</td><td>"
      << a.foci.size()
      << (a.foci.size() == 1 ? " (all alike)"
          : a.foci.empty()   ? ""
                             : " different")
      << "</td></tr>";
  }
  h << "</table>";
  return h.str();
}

}  // namespace

void writeReport(const Layout& layout, const fs::path& out) {
  const Plan plan = Plan::read(layout);
  // The report's columns: the swept parameters in the plan's order (scenario and seed too).
  std::vector<std::string> params;
  std::vector<Row> rows;
  rows.reserve(plan.size());
  for (std::size_t i = 0; i < plan.size(); ++i) {
    const Job j = plan.at(i);
    for (const auto& [k, v] : j.params.items())
      if (std::find(params.begin(), params.end(), k) == params.end()) params.push_back(k);
    Row r;
    r.id = j.id;
    r.scenario = j.scenario.stem().string();
    for (const auto& p : params) r.values.push_back(j.params.value(p, ojson()));
    r.state = jobState(layout, j.id);
    std::optional<nlohmann::json> summary;
    if (r.state.kind == JobState::Kind::kDone) {
      std::ifstream in(layout.runDir(j.id) / "summary.json");
      try {
        summary = nlohmann::json::parse(in);
      } catch (const nlohmann::json::exception&) {
        summary.reset();
      }
    }
    r.seed = j.seed ? std::to_string(*j.seed) : std::string();
    if (summary) {
      const auto& s = *summary;
      r.has_result = true;
      if (r.seed.empty() && s.contains("seed")) r.seed = s["seed"].dump();
      if (s.contains("focus_sequence"))
        for (const auto& f : s["focus_sequence"])
          r.focus += (r.focus.empty() ? "" : " ") + (!f.is_string() ? f.dump()
                                                     : f.get<std::string>().empty()
                                                         ? std::string("none")
                                                         : f.get<std::string>());
      // A maximum over no measurement is no figure (summary.json says 0 there).
      const auto measured = [&](const char* part, const char* list, const char* count) {
        return s.contains(part) &&
               ((s[part].contains(list) && s[part][list].is_array() && !s[part][list].empty()) ||
                (s[part].contains(count) && s[part][count].is_number() &&
                 s[part][count].get<double>() > 0));
      };
      if (measured("audio", "events", "")) r.audio_err = number(s, "audio", "max_event_error_deg");
      if (measured("audio", "", "frames_still"))
        r.audio_still = number(s, "audio", "mean_frame_error_still_deg");
      if (measured("vision", "centre_errors", ""))
        r.vision_err = number(s, "vision", "max_centre_error_cm");
      if (s.contains("real_time_factor") && s["real_time_factor"].is_number())
        r.rtf = s["real_time_factor"].get<double>();
      if (!r.state.passed) r.why = failedChecks(s);
    } else if (r.state.kind == JobState::Kind::kFailed) {
      r.why = !r.state.error.empty() ? r.state.error : r.state.detail;
    }
    rows.push_back(std::move(r));
  }
  for (auto& r : rows) r.values.resize(params.size());  // columns that came later
  const auto column = [&](const std::string& p) {
    return static_cast<std::size_t>(std::find(params.begin(), params.end(), p) - params.begin());
  };
  const auto valueOf = [&](const Row& r, const std::string& p) {
    const auto& v = r.values[column(p)];
    return v.is_null() ? std::string() : valueText(v);
  };
  // results.csv
  std::ostringstream csv;
  csv << "id,scenario,seed";
  for (const auto& p : params)
    if (p != "seed" && p != "scenario") csv << "," << csvField(p);
  csv << ",state,exit_status,attempts,passed,focus_sequence,audio_max_event_error_deg,"
         "audio_mean_frame_error_still_deg,vision_max_centre_error_cm,real_time_factor,why\n";
  for (const auto& r : rows) {
    csv << r.id << "," << csvField(r.scenario) << "," << r.seed;
    for (const auto& p : params)
      if (p != "seed" && p != "scenario") csv << "," << csvField(valueOf(r, p));
    csv << "," << kindName(r.state.kind) << ","
        << (r.state.exit_status ? std::to_string(*r.state.exit_status)
            : r.state.signal    ? "signal " + std::to_string(*r.state.signal)
                                : "")
        << "," << r.state.attempts << "," << (r.state.passed ? 1 : 0) << "," << csvField(r.focus)
        << "," << fmt(r.audio_err) << "," << fmt(r.audio_still) << "," << fmt(r.vision_err) << ","
        << fmt(r.rtf) << "," << csvField(r.why) << "\n";
  }
  // report.html
  int passed = 0;
  int done = 0;
  int failed = 0;
  int results = 0;
  for (const auto& r : rows) {
    passed += r.state.passed ? 1 : 0;
    done += r.state.kind == JobState::Kind::kDone ? 1 : 0;
    failed += r.state.kind == JobState::Kind::kFailed ? 1 : 0;
    results += r.has_result ? 1 : 0;
  }
  // Seeds are replicates, not a parameter: the plots and tables group by the real parameters
  // (the scenario among them) and aggregate over the seeds.
  std::vector<std::string> swept;
  std::set<std::string> seeds;
  for (const auto& r : rows) seeds.insert(r.seed);
  for (const auto& p : params)
    if (p != "seed" && group(rows, column(p)).labels.size() > 1) swept.push_back(p);
  const std::string& title = plan.name();
  std::ostringstream h;
  h << "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << html(title)
    << " – avsa sweep</title><style>body{font-family:sans-serif;margin:24px;color:#222}"
       ".plots{display:flex;flex-wrap:wrap;gap:16px}.plot{background:#fff;border:1px solid #ccc}"
       "table{border-collapse:collapse;font-size:12px;margin:8px 0}td,th{border:1px solid "
       "#ccc;padding:2px 6px}caption{text-align:left;font-weight:bold;padding:4px 0}"
       ".pass{color:#1a7f37}.fail{color:#c0392b}.empty{color:#666;font-style:italic}</style>"
       "</head><body>";
  h << "<h1 id=\"title\">" << html(title) << "</h1><p class=\"dir\">avsa sweep in "
    << html(fs::absolute(layout.dir).lexically_normal().string()) << "</p><p id=\"totals\">"
    << rows.size() << " jobs: " << done << " done (" << passed << " passed, " << done - passed
    << " failed a check), " << failed << " failed, " << rows.size() - done - failed
    << " pending or running";
  if (seeds.size() > 1)
    h << "; " << seeds.size() << " seeds per combination, aggregated as replicates";
  h << ".</p>";
  // Why jobs did not pass, most common first.
  {
    std::map<std::string, std::vector<std::string>> reasons;
    for (const auto& r : rows)
      if (!r.why.empty()) reasons[r.why].push_back(r.id);
    if (!reasons.empty()) {
      std::vector<std::pair<std::string, std::vector<std::string>>> sorted(reasons.begin(),
                                                                           reasons.end());
      std::stable_sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) {
        return a.second.size() > b.second.size();
      });
      h << "<h2>Why jobs did not pass</h2><table id=\"failures\"><tr><th>jobs</th><th>failed "
           "check or error</th><th>ids</th></tr>";
      for (const auto& [why, ids] : sorted) {
        std::string list;
        for (std::size_t k = 0; k < ids.size() && k < 10; ++k) list += (k ? " " : "") + ids[k];
        if (ids.size() > 10) list += " …";
        h << "<tr><td>" << ids.size() << "</td><td class=\"why\">" << html(why) << "</td><td>"
          << list << "</td></tr>";
      }
      h << "</table>";
    }
  }
  Groups all;
  all.labels = {"all jobs"};
  all.of_row.assign(rows.size(), 0);
  h << "<h2>Pass rate</h2><div class=\"plots\">";
  if (swept.empty()) h << barChart("Pass rate", "all jobs", all, rows);
  for (const auto& p : swept) h << barChart("Pass rate by " + p, p, group(rows, column(p)), rows);
  // A heat map for each pair of real parameters (at most six pairs).
  int maps = 0;
  for (std::size_t a = 0; a < swept.size(); ++a)
    for (std::size_t b = a + 1; b < swept.size() && maps < 6; ++b, ++maps)
      h << heatMap("Pass rate by " + swept[a] + " and " + swept[b], swept[a], swept[b],
                   group(rows, column(swept[a])), group(rows, column(swept[b])), rows);
  h << "</div>";
  // Aggregates: per value of each parameter, and per combination when seeds replicate it.
  h << "<h2>By parameter value</h2>";
  if (swept.empty()) h << aggregateTable("All jobs", "jobs", all.labels, all.of_row, rows);
  for (const auto& p : swept) {
    const auto g = group(rows, column(p));
    h << aggregateTable("By " + p, p, g.labels, g.of_row, rows);
  }
  if (seeds.size() > 1 && swept.size() > 1) {
    std::vector<std::string> labels;
    std::vector<int> of_row;
    for (const auto& r : rows) {
      std::string combo;
      for (const auto& p : swept) combo += (combo.empty() ? "" : ", ") + p + " " + valueOf(r, p);
      auto it = std::find(labels.begin(), labels.end(), combo);
      if (it == labels.end()) it = labels.insert(labels.end(), combo);
      of_row.push_back(static_cast<int>(it - labels.begin()));
    }
    h << aggregateTable("By combination, over the seeds", "combination", labels, of_row, rows);
  }
  h << "<h2>Errors</h2>";
  if (results == 0) {
    h << "<p class=\"empty\" id=\"no-results\">No job has a result yet (" << failed << " failed, "
      << rows.size() - done - failed
      << " pending or running): nothing to plot; the failures are listed above.</p>";
  } else {
    h << "<div class=\"plots\">";
    const auto errors = [&](const std::string& p, const Groups& g) {
      h << stripChart("Audio direction error by " + p, p, "max onset error (deg)", g, rows,
                      &Row::audio_err)
        << stripChart("Vision centre error by " + p, p, "max centre error (cm)", g, rows,
                      &Row::vision_err);
    };
    if (swept.empty()) errors("all jobs", all);
    for (const auto& p : swept) errors(p, group(rows, column(p)));
    h << "</div>";
  }
  // The jobs, up to a page's worth (results.csv has them all).
  constexpr std::size_t kMaxTableRows = 2000;
  h << "<h2>Jobs</h2>";
  if (rows.size() > kMaxTableRows)
    h << "<p>The first " << kMaxTableRows << " of " << rows.size()
      << " jobs; results.csv has every one.</p>";
  h << "<table id=\"jobs\"><tr><th>id</th><th>scenario</th><th>seed</th>";
  for (const auto& p : params)
    if (p != "seed" && p != "scenario") h << "<th>" << html(p) << "</th>";
  h << "<th>state</th><th>passed</th><th>why not</th><th>focus sequence</th><th>audio err "
       "(deg)</th><th>vision err (cm)</th><th>RTF</th><th>run</th></tr>";
  for (std::size_t i = 0; i < rows.size() && i < kMaxTableRows; ++i) {
    const auto& r = rows[i];
    h << "<tr><td>" << r.id << "</td><td>" << html(r.scenario) << "</td><td>" << r.seed << "</td>";
    for (const auto& p : params)
      if (p != "seed" && p != "scenario") h << "<td>" << html(valueOf(r, p)) << "</td>";
    const fs::path rel = fs::relative(layout.runDir(r.id) / "report.html", out);
    h << "<td>" << kindName(r.state.kind)
      << (r.state.kind == JobState::Kind::kRunning && !r.state.detail.empty()
              ? ": " + html(r.state.detail)
              : std::string())
      << "</td><td class=\"" << (r.state.passed ? "pass\">yes" : "fail\">no")
      << "</td><td class=\"why\">" << html(r.why) << "</td><td>" << html(r.focus) << "</td><td>"
      << fmt(r.audio_err) << "</td><td>" << fmt(r.vision_err) << "</td><td>" << fmt(r.rtf)
      << "</td><td>"
      << (r.has_result ? "<a href=\"" + html(rel.string()) + "\">report</a>" : std::string())
      << "</td></tr>";
  }
  h << "</table></body></html>\n";
  fs::create_directories(out);
  writeFileAtomically(out / "results.csv", csv.str());
  writeFileAtomically(out / "report.html", h.str());
}

}  // namespace avsa::experiment::sweep
