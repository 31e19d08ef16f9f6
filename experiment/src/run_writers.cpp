// The run's report files (docs/loop.md, "Outputs"): Table 1 as Markdown and CSV, the per-frame
// audio directions, the plots, summary.json and report.html.
#include <algorithm>
#include <cstdio>
#include <sstream>

#include "avsa/common/atomic_file.hpp"
#include "avsa/experiment/plots.hpp"
#include "avsa/experiment/png.hpp"
#include "recorder.hpp"
#include "report_format.hpp"
#include "run_checks.hpp"
#include "run_figures.hpp"

namespace avsa::experiment {

namespace fs = std::filesystem;
using report::angleDiff;
using report::fmt1;
using report::triple;

nlohmann::json RunRecorder::finish(const attention::AttentionLoop& loop, double wall_s) {
  if (video_.isOpened()) video_.release();
  nlohmann::json s = metrics(loop, wall_s);
  const auto [checks, passed] = checkExpectations(scenario_.expect, s);
  s["checks"] = checks;
  s["passed"] = passed;
  log({{"type", "end"}, {"t", s["sim_time_s"].get<double>()}, {"passed", passed}});
  events_.close();
  writeAudioDirections(dir_ / "audio_directions.csv");
  writeTable(dir_ / "table1.md", dir_ / "table1.csv");
  writePngAtomically(
      dir_ / "spectrogram.png",
      spectrogramPlot(spectrogram_ ? *spectrogram_ : SpectrogramColumns(1.0), pitch_marks_));
  writePngAtomically(dir_ / "directions.png",
                     directionPlot(direction_marks_, std::max(1.0, robot_.now()),
                                   "sound direction (report frame, + right); red measured, "
                                   "black truth"));
  writePngAtomically(dir_ / "map.png",
                     mapPlot(last_map_, MapScene::of(scenario_, player_, robot_), 600));
  writeFileAtomically(dir_ / "summary.json", s.dump(2) + "\n");
  writeHtml(s);
  return s;
}

void RunRecorder::writeAudioDirections(const fs::path& file) const {
  std::ostringstream csv;
  csv << "t,object,measured_deg,truth_deg,error_deg,robot_moving\n";
  for (const auto& e : frame_errors_) {
    char b[160];
    std::snprintf(b, sizeof(b), "%.4f,%s,%.3f,%.3f,%.3f,%d\n", e.t, e.object.c_str(), e.measured,
                  e.truth, angleDiff(e.measured, e.truth), e.moving ? 1 : 0);
    csv << b;
  }
  writeFileAtomically(file, csv.str());
}

void RunRecorder::writeTable(const fs::path& md, const fs::path& csv) const {
  std::ostringstream m;
  std::ostringstream c;
  m << "# Table 1: " << scenario_.name << " (seed " << scenario_.seed << ")\n\n"
    << "Report frame (x right, y up, z forward), cm; angles in degrees, H positive right. "
       "Corners: local 3D coordinates in the left camera (x right, y up, z depth).\n\n"
    << "| t | sim time (s) | object | corners (cm) | attention H | attention V | sound H | "
       "center (cm) | ground truth (cm) |\n|---|---|---|---|---|---|---|---|---|\n";
  c << "t,sim_time_s,object,corners_cm,attention_h_deg,attention_v_deg,sound_h_deg,center_cm,"
       "measured_cm\n";
  const auto& rf = robot_.world().reportFrame();
  for (const auto& k : keys_) {
    for (const auto& o : k.map.objects) {
      std::string corners;
      if (const auto it = k.corners_cm.find(o.name); it != k.corners_cm.end()) {
        for (const auto& p : it->second) corners += (corners.empty() ? "" : " ") + triple(p);
      }
      const bool focus = k.focus && *k.focus == o.name;
      const std::string h = focus ? fmt1(k.focus_angles.h_deg) : "";
      const std::string v = focus ? fmt1(k.focus_angles.v_deg) : "";
      std::string sound;
      if (const auto it = k.sound_h.find(o.name); it != k.sound_h.end()) sound = fmt1(it->second);
      const std::string centre =
          o.localised_by_vision ? triple(rf.fromWorldCm(o.center_world)) : "";
      std::string truth;
      if (const auto it = k.truth_world.find(o.name); it != k.truth_world.end())
        truth = triple(rf.fromWorldCm(it->second));
      m << "| " << k.key << " | " << fmt1(k.t) << " | " << o.name << (focus ? " **(focus)**" : "")
        << " | " << corners << " | " << h << " | " << v << " | " << sound << " | " << centre
        << " | " << truth << " |\n";
      c << k.key << ',' << fmt1(k.t) << ',' << o.name << ",\"" << corners << "\"," << h << ',' << v
        << ',' << sound << ",\"" << centre << "\",\"" << truth << "\"\n";
    }
  }
  writeFileAtomically(md, m.str());
  writeFileAtomically(csv, c.str());
}

void RunRecorder::writeHtml(const nlohmann::json& s) const {
  std::ostringstream h;
  h << "<!doctype html><html><head><meta charset=\"utf-8\"><title>avsa run: " << scenario_.name
    << "</title><style>body{font-family:sans-serif;max-width:1200px;margin:1em auto}"
       "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:2px 6px;font-size:13px}"
       "img{max-width:100%}.ok{color:#070}.bad{color:#b00}.na{color:#666}</style></head><body>"
    << "<h1>" << scenario_.name << "</h1><p>Scenario <code>" << scenario_.file.string()
    << "</code>, seed " << scenario_.seed << "; simulated " << fmt1(s["sim_time_s"].get<double>())
    << " s in " << fmt1(s["wall_time_s"].get<double>()) << " s (real-time factor "
    << fmt1(s["real_time_factor"].get<double>()) << ").</p><h2>Checks</h2><ul>";
  for (const auto& c : s["checks"]) {
    const bool ok = c["passed"].get<bool>();
    const bool evaluated = c.value("evaluated", true);
    h << "<li class=\"" << (!evaluated ? "na" : (ok ? "ok" : "bad")) << "\">"
      << (!evaluated ? "not evaluated" : (ok ? "passed" : "FAILED")) << ": "
      << c["name"].get<std::string>() << " (" << c["detail"].get<std::string>() << ")</li>";
  }
  h << "</ul><h2>Focus of attention</h2><p>";
  for (const auto& k : s["keys"]) {
    h << "t = " << k["key"].get<std::string>() << ": <b>" << k["focus"].get<std::string>()
      << "</b>";
    if (!k["margin"].is_null()) {
      const double m = k["margin"].get<double>();
      h << " <span class=\"" << (m < 0.05 ? "bad" : "ok") << "\">(margin " << report::fmt3(m)
        << ")</span>";
    }
    h << " &nbsp; ";
  }
  h << "</p><p>Focus changes: ";
  for (const auto& f : s["focus_changes"]) {
    h << "t = " << fmt1(f["t"].get<double>()) << " s "
      << (f["from"].is_null() ? "none" : f["from"].get<std::string>()) << " &rarr; "
      << f["to"].get<std::string>() << " (" << f["cause"]["kind"].get<std::string>();
    if (f.contains("margin"))
      h << ", " << report::fmt3(f["to_value"].get<double>()) << " against "
        << report::fmt3(f["from_value"].get<double>()) << ", margin "
        << report::fmt3(f["margin"].get<double>());
    h << ") &nbsp; ";
  }
  h << "</p><h2>Table 1</h2><table><tr><th>t</th><th>object</th><th>corners (cm)</th>"
       "<th>H</th><th>V</th><th>sound H</th><th>center (cm)</th><th>truth (cm)</th></tr>";
  // The rows again, from the CSV's fields.
  const auto& rf = robot_.world().reportFrame();
  for (const auto& k : keys_) {
    for (const auto& o : k.map.objects) {
      const bool focus = k.focus && *k.focus == o.name;
      std::string corners;
      if (const auto it = k.corners_cm.find(o.name); it != k.corners_cm.end())
        for (const auto& p : it->second) corners += triple(p) + " ";
      std::string sound;
      if (const auto it = k.sound_h.find(o.name); it != k.sound_h.end()) sound = fmt1(it->second);
      std::string truth;
      if (const auto it = k.truth_world.find(o.name); it != k.truth_world.end())
        truth = triple(rf.fromWorldCm(it->second));
      h << "<tr><td>" << k.key << "</td><td>" << (focus ? "<b>" + o.name + "</b>" : o.name)
        << "</td><td>" << corners << "</td><td>" << (focus ? fmt1(k.focus_angles.h_deg) : "")
        << "</td><td>" << (focus ? fmt1(k.focus_angles.v_deg) : "") << "</td><td>" << sound
        << "</td><td>" << (o.localised_by_vision ? triple(rf.fromWorldCm(o.center_world)) : "")
        << "</td><td>" << truth << "</td></tr>";
    }
  }
  h << "</table><p><a href=\"table1.csv\">table1.csv</a> &middot; <a "
       "href=\"table1.md\">table1.md</a>"
       " &middot; <a href=\"summary.json\">summary.json</a> &middot; <a href=\"events.jsonl\">"
       "events.jsonl</a></p><h2>Left camera at the key timestamps</h2>";
  for (const auto& k : keys_)
    h << "<figure style=\"display:inline-block;width:48%\"><img src=\"key_t" << k.key
      << ".png\"><figcaption>t = " << k.key << " (" << fmt1(k.t) << " s), focus "
      << (k.focus ? *k.focus : "none") << "</figcaption></figure>";
  h << "<h2>Audition</h2><img src=\"spectrogram.png\"><br><img src=\"directions.png\">"
       "<h2>Map</h2><img src=\"map.png\">";
  if (fs::exists(dir_ / "run.mp4"))
    h << "<h2>Video</h2><video controls src=\"run.mp4\" style=\"max-width:100%\"></video>"
         "<p><a href=\"run.mp4\">run.mp4</a></p>";
  h << "</body></html>\n";
  writeFileAtomically(dir_ / "report.html", h.str());
}

}  // namespace avsa::experiment
