#include "avsa/sim/scenario.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>

#include "avsa/robot/error.hpp"
#include "avsa/robot/yaml_fields.hpp"

namespace avsa::sim {
namespace {

namespace fs = std::filesystem;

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

std::string fmtNumber(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%g", v);
  return b;
}

// Documented ranges (docs/scenario-format.md): values beyond them are mistakes, and some would
// hold the loop for hours.
constexpr double kMaxPositionCm = 2000.0;  // 20 m from the report origin
constexpr double kMaxActionS = 600.0;      // one wait or timeout
constexpr double kMaxTimelineS = 3600.0;   // the whole timeline
constexpr double kMaxSpeedCmS = 1000.0;
constexpr double kMaxF0Hz = 20000.0;
constexpr double kMinLevelDbSpl = -20.0;
constexpr double kMaxLevelDbSpl = 140.0;

struct Reader {
  fs::path file;
  std::span<const ScenarioOverride> overrides;

  /// An error in a value that a --set gave names that --set (the file has no line for it).
  [[noreturn]] void fail(const YAML::Node& n, const std::string& field,
                         const std::string& expected) const {
    std::string f = dotted(field);
    if (f.rfind("scenario.", 0) == 0) f.erase(0, 9);  // the file's top-level keys
    for (const auto& o : overrides) {
      const bool inside = f == o.path || f.rfind(o.path + ".", 0) == 0;
      const bool around = o.path.rfind(f + ".", 0) == 0;
      if (inside || around)
        throw Error(file.string() + ": --set " + o.path + "=" + o.value + ": " + field +
                    ": expected " + expected);
    }
    yaml::fail(file, n, field, expected);
  }
  double number(const YAML::Node& n, const std::string& field) const {
    double v = 0.0;
    try {
      if (!n || !n.IsScalar()) fail(n, field, "a number");
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(n, field, "a number");
    }
    if (!std::isfinite(v)) fail(n, field, "a finite number");  // NaN and inf reach no model
    return v;
  }
  double positive(const YAML::Node& n, const std::string& field) const {
    const double v = number(n, field);
    if (!(v > 0.0)) fail(n, field, "a positive number");
    return v;
  }
  /// A positive number at most `max` (`unit` names it in the message).
  double positive(const YAML::Node& n, const std::string& field, double max,
                  const std::string& unit) const {
    const double v = positive(n, field);
    if (v > max) fail(n, field, "a positive number at most " + fmtNumber(max) + " " + unit);
    return v;
  }
  std::string text(const YAML::Node& n, const std::string& field) const {
    if (!n || !n.IsScalar() || n.as<std::string>().empty()) fail(n, field, "a non-empty string");
    return n.as<std::string>();
  }
  void keys(const YAML::Node& n, const std::string& where, const std::set<std::string>& k) const {
    if (!n.IsMap()) fail(n, where, "a mapping");
    for (const auto& kv : n) {
      const auto key = kv.first.as<std::string>();
      if (k.count(key) == 0)
        fail(kv.first, where + "." + key, "one of the known keys (unknown key)");
    }
  }
  Eigen::Vector3d vec3(const YAML::Node& n, const std::string& field) const {
    if (!n || !n.IsSequence() || n.size() != 3) fail(n, field, "a list of three numbers [x, y, z]");
    const Eigen::Vector3d v(number(n[0], field + "[0]"), number(n[1], field + "[1]"),
                            number(n[2], field + "[2]"));
    for (int i = 0; i < 3; ++i)
      if (std::abs(v[i]) > kMaxPositionCm)
        fail(n[i], field + "[" + std::to_string(i) + "]",
             "at most " + fmtNumber(kMaxPositionCm) + " cm in magnitude");
    return v;
  }
  int integer(const YAML::Node& n, const std::string& field, int lo, int hi) const {
    const double v = number(n, field);
    if (v < lo || v > hi || v != std::floor(v))
      fail(n, field, "an integer " + std::to_string(lo) + " to " + std::to_string(hi));
    return static_cast<int>(v);
  }
  bool boolean(const YAML::Node& n, const std::string& field) const {
    try {
      if (n && n.IsScalar()) return n.as<bool>();
    } catch (const YAML::Exception&) {
    }
    fail(n, field, "true or false");
  }
};

/// An absorption: one number for every band, or one per octave band (125 Hz to 8 kHz).
OctaveBands parseBands(const Reader& r, const YAML::Node& n, const std::string& field) {
  const std::string expected = "an energy absorption 0..1, or a list of " +
                               std::to_string(kOctaveBandsHz.size()) +
                               " of them (octave bands 125 Hz to 8 kHz)";
  OctaveBands out{};
  if (n.IsScalar()) {
    out.fill(r.number(n, field));
  } else if (n.IsSequence() && n.size() == out.size()) {
    for (std::size_t b = 0; b < out.size(); ++b)
      out[b] = r.number(n[b], field + "[" + std::to_string(b) + "]");
  } else {
    r.fail(n, field, expected);
  }
  for (std::size_t b = 0; b < out.size(); ++b) {
    if (!(out[b] >= 0.0 && out[b] <= 1.0)) r.fail(n.IsSequence() ? n[b] : n, field, expected);
  }
  return out;
}

/// audio.room (docs/scenario-format.md): the shoebox in the world frame (metres, the model's
/// frame), its order, absorption per surface and band, air and late tail. Defaults: the
/// flute/violin room, order 12, absorption 0.3, air at 20 C and 50 %, the tail on.
RoomConfig parseRoom(const Reader& r, const YAML::Node& n) {
  r.keys(n, "audio.room",
         {"world_min_m", "world_max_m", "max_order", "absorption", "air", "late_tail",
          "update_distance_m"});
  RoomConfig room;
  room.enabled = true;
  room.max_order = 12;
  room.air.enabled = true;
  room.late_tail = true;
  const auto corner = [&](const char* key, Eigen::Vector3d& out) {
    const std::string field = std::string("audio.room.") + key;
    const YAML::Node c = n[key];
    if (!c) return;
    if (!c.IsSequence() || c.size() != 3) r.fail(c, field, "a list of three numbers [x, y, z] (m)");
    for (std::size_t i = 0; i < 3; ++i) {
      const double v = r.number(c[i], field + "[" + std::to_string(i) + "]");
      if (std::abs(v) > 1000.0) r.fail(c[i], field, "at most 1000 m in magnitude");
      out[static_cast<Eigen::Index>(i)] = v;
    }
  };
  corner("world_min_m", room.min_corner);
  corner("world_max_m", room.max_corner);
  for (int a = 0; a < 3; ++a) {
    if (!(room.max_corner[a] > room.min_corner[a]))
      r.fail(n["world_max_m"] ? n["world_max_m"] : n, "audio.room.world_max_m",
             "a corner above world_min_m on every axis");
  }
  if (n["max_order"]) {
    const double o = r.number(n["max_order"], "audio.room.max_order");
    if (o < 0 || o > RoomConfig::kMaxOrder || o != std::floor(o))
      r.fail(n["max_order"], "audio.room.max_order",
             "an integer 0 to " + std::to_string(RoomConfig::kMaxOrder));
    room.max_order = static_cast<int>(o);
  }
  room.absorption = RoomConfig::uniformAbsorption(0.3);
  if (const YAML::Node ab = n["absorption"]) {
    if (ab.IsMap()) {
      static const std::array<const char*, 6> kSurfaces = {"x_min", "x_max", "y_min",
                                                           "y_max", "floor", "ceiling"};
      r.keys(ab, "audio.room.absorption",
             {"x_min", "x_max", "y_min", "y_max", "floor", "ceiling", "walls"});
      for (std::size_t w = 0; w < 6; ++w) {
        const std::string field = std::string("audio.room.absorption.") + kSurfaces[w];
        if (ab[kSurfaces[w]]) {
          room.absorption[w] = parseBands(r, ab[kSurfaces[w]], field);
        } else if (w < 4 && ab["walls"]) {
          room.absorption[w] = parseBands(r, ab["walls"], "audio.room.absorption.walls");
        } else {
          r.fail(ab, field,
                 std::string("an absorption for every surface (") + kSurfaces[w] +
                     (w < 4 ? " or walls" : "") + " is missing)");
        }
      }
    } else {
      room.absorption.fill(parseBands(r, ab, "audio.room.absorption"));
    }
  }
  if (const YAML::Node air = n["air"]) {
    if (air.IsMap()) {
      r.keys(air, "audio.room.air", {"temperature_c", "humidity_percent", "pressure_kpa"});
      const auto value = [&](const char* key, double lo, double hi, const char* unit, double& out) {
        if (!air[key]) return;
        const std::string field = std::string("audio.room.air.") + key;
        const double v = r.number(air[key], field);
        if (!(v >= lo && v <= hi))
          r.fail(air[key], field, fmtNumber(lo) + " to " + fmtNumber(hi) + " " + unit);
        out = v;
      };
      value("temperature_c", -50.0, 60.0, "degrees C", room.air.temperature_c);
      value("humidity_percent", 0.0, 100.0, "%", room.air.humidity_percent);
      value("pressure_kpa", 10.0, 200.0, "kPa", room.air.pressure_kpa);
    } else {
      room.air.enabled = r.boolean(air, "audio.room.air");
    }
  }
  if (n["late_tail"]) room.late_tail = r.boolean(n["late_tail"], "audio.room.late_tail");
  if (n["update_distance_m"])
    room.update_distance_m =
        r.positive(n["update_distance_m"], "audio.room.update_distance_m", 1.0, "m");
  return room;
}

/// A MIDI key: a number 0..127 or a note name (C4 = 60, A4 = 69; sharps '#', flats 'b').
int parseKey(const Reader& r, const YAML::Node& n, const std::string& field) {
  const std::string expected = "a MIDI key 0..127 or a note name such as G3, C#5, Bb4";
  if (!n || !n.IsScalar()) r.fail(n, field, expected);
  const auto text = n.as<std::string>();
  if (!text.empty() && (std::isdigit(static_cast<unsigned char>(text[0])) != 0))
    return r.integer(n, field, 0, 127);
  static const std::map<char, int> kSteps = {{'C', 0}, {'D', 2}, {'E', 4}, {'F', 5},
                                             {'G', 7}, {'A', 9}, {'B', 11}};
  const auto step = text.empty() ? kSteps.end() : kSteps.find(text[0]);
  if (step == kSteps.end()) r.fail(n, field, expected);
  std::size_t i = 1;
  int key = step->second;
  if (i < text.size() && (text[i] == '#' || text[i] == 'b')) key += text[i++] == '#' ? 1 : -1;
  int octave = 0;
  const auto [end, ec] = std::from_chars(text.data() + i, text.data() + text.size(), octave);
  if (ec != std::errc() || end != text.data() + text.size()) r.fail(n, field, expected);
  key += 12 * (octave + 1);
  if (key < 0 || key > 127) r.fail(n, field, expected);
  return key;
}

InstrumentSignal parseInstrument(const Reader& r, const YAML::Node& n, const std::string& where) {
  InstrumentSignal in;
  r.keys(n, where, {"program", "soundfont", "notes", "midi", "vibrato_cents", "vibrato_rate_hz"});
  if (const auto p = n["program"]) {
    static const std::map<std::string, int> kPrograms = {
        {"piano", 0},    {"guitar", 24}, {"violin", 40},   {"viola", 41}, {"cello", 42},
        {"trumpet", 56}, {"oboe", 68},   {"clarinet", 71}, {"flute", 73}};
    const std::string expected =
        "a GM program 0..127 (0-based) or piano, guitar, violin, viola, cello, trumpet, oboe, "
        "clarinet, flute";
    if (!p.IsScalar()) r.fail(p, where + ".program", expected);
    const auto it = kPrograms.find(p.as<std::string>());
    if (it != kPrograms.end()) {
      in.program = it->second;
    } else {
      double v = -1.0;
      try {
        v = p.as<double>();
      } catch (const YAML::Exception&) {
      }
      if (!(v >= 0 && v <= 127) || v != std::floor(v)) r.fail(p, where + ".program", expected);
      in.program = static_cast<int>(v);
    }
  }
  const auto file = [&](const YAML::Node& v, const std::string& field) {
    fs::path f = r.text(v, field);
    if (f.is_relative()) f = r.file.parent_path() / f;
    std::error_code ec;
    if (!fs::is_regular_file(f, ec)) r.fail(v, field, "an existing file (" + f.string() + ")");
    return f;
  };
  if (n["soundfont"]) in.soundfont = file(n["soundfont"], where + ".soundfont");
  if (n["midi"]) in.midi = file(n["midi"], where + ".midi");
  if (const auto notes = n["notes"]) {
    if (!notes.IsSequence() || notes.size() == 0 || notes.size() > 100000)
      r.fail(notes, where + ".notes", "a list of {key, start_s, duration_s, velocity}");
    for (std::size_t i = 0; i < notes.size(); ++i) {
      const std::string f = where + ".notes[" + std::to_string(i) + "]";
      const YAML::Node m = notes[i];
      r.keys(m, f, {"key", "start_s", "duration_s", "velocity"});
      InstrumentNote note;
      note.key = parseKey(r, m["key"], f + ".key");
      if (m["start_s"]) {
        note.start_s = r.number(m["start_s"], f + ".start_s");
        if (note.start_s < 0.0 || note.start_s > 3600.0)
          r.fail(m["start_s"], f + ".start_s", "0 to 3600 s");
      }
      if (m["duration_s"])
        note.duration_s = r.positive(m["duration_s"], f + ".duration_s", 600.0, "s");
      if (m["velocity"]) note.velocity = r.integer(m["velocity"], f + ".velocity", 1, 127);
      in.notes.push_back(note);
    }
  }
  if (in.notes.empty() == in.midi.empty()) r.fail(n, where, "exactly one of notes and midi");
  if (const auto v = n["vibrato_cents"]) {
    in.vibrato_cents = r.number(v, where + ".vibrato_cents");
    if (in.vibrato_cents < 0.0 || in.vibrato_cents > 200.0)
      r.fail(v, where + ".vibrato_cents", "0 to 200 cents");
  }
  if (const auto v = n["vibrato_rate_hz"])
    in.vibrato_rate_hz = r.positive(v, where + ".vibrato_rate_hz", 20.0, "Hz");
  return in;
}

SpeechSignal parseSpeech(const Reader& r, const YAML::Node& n, const std::string& where) {
  SpeechSignal sp;
  if (n.IsScalar()) {
    sp.text = r.text(n, where);
    return sp;
  }
  r.keys(n, where, {"text", "voice", "pitch", "range", "words_per_minute", "pause_s"});
  sp.text = r.text(n["text"], where + ".text");
  if (n["voice"]) sp.voice = r.text(n["voice"], where + ".voice");
  if (n["pitch"]) sp.pitch = r.integer(n["pitch"], where + ".pitch", 0, 100);
  if (n["range"]) sp.range = r.integer(n["range"], where + ".range", 0, 100);
  if (n["words_per_minute"])
    sp.words_per_minute = r.integer(n["words_per_minute"], where + ".words_per_minute", 80, 450);
  if (const auto v = n["pause_s"]) {
    sp.pause_s = r.number(v, where + ".pause_s");
    if (sp.pause_s < 0.0 || sp.pause_s > 60.0) r.fail(v, where + ".pause_s", "0 to 60 s");
  }
  return sp;
}

/// `pattern` or {pattern, facing: [x, y, z]} (a report-frame direction; default: toward the
/// robot from the object's start position).
Directivity parseDirectivity(const Reader& r, const YAML::Node& n, const std::string& where,
                             const Eigen::Vector3d& position_cm) {
  static const std::map<std::string, Directivity::Pattern> kPatterns = {
      {"omni", Directivity::Pattern::kOmni},
      {"cardioid", Directivity::Pattern::kCardioid},
      {"supercardioid", Directivity::Pattern::kSupercardioid},
      {"instrument", Directivity::Pattern::kInstrument}};
  const std::string expected = "omni, cardioid, supercardioid or instrument";
  Directivity d;
  const YAML::Node p = n.IsMap() ? n["pattern"] : n;
  if (n.IsMap()) r.keys(n, where, {"pattern", "facing"});
  const std::string field = n.IsMap() ? where + ".pattern" : where;
  if (!p || !p.IsScalar()) r.fail(p ? p : n, field, expected);
  const auto it = kPatterns.find(p.as<std::string>());
  if (it == kPatterns.end()) r.fail(p, field, expected);
  d.pattern = it->second;
  Eigen::Vector3d facing = -position_cm;
  if (n.IsMap() && n["facing"]) {
    facing = r.vec3(n["facing"], where + ".facing");
    if (!(facing.norm() > 1e-9)) r.fail(n["facing"], where + ".facing", "a non-zero direction");
  }
  if (!(facing.norm() > 1e-9))
    r.fail(n, where, "a facing direction (the object is at the robot's origin)");
  d.facing_world = (robot::ReportFrame::worldFromReportRotation() * facing).normalized();
  return d;
}

SoundSource parseSound(const Reader& r, const YAML::Node& n, const std::string& where,
                       const std::string& object, const std::string& body) {
  SoundSource s;
  s.name = object;
  s.body = body;
  s.start_s = 0.0;  // silent until a `play` action switches it on
  s.stop_s = 0.0;
  if (n.IsScalar()) {
    const auto preset = n.as<std::string>();
    if (preset == "flute") {
      s.signal = HarmonicTone::flute();
    } else if (preset == "violin") {
      s.signal = HarmonicTone::violin();
    } else {
      r.fail(n, where,
             "flute, violin or a mapping {preset|f0_hz|wav|noise|instrument|speech, level_db_spl}");
    }
    return s;
  }
  r.keys(n, where,
         {"preset", "f0_hz", "harmonics", "vibrato", "wav", "noise", "instrument", "speech",
          "level_db_spl", "directivity"});
  int kinds = 0;
  if (n["preset"]) {
    ++kinds;
    const auto p = r.text(n["preset"], where + ".preset");
    if (p == "flute") {
      s.signal = HarmonicTone::flute();
    } else if (p == "violin") {
      s.signal = HarmonicTone::violin();
    } else {
      r.fail(n["preset"], where + ".preset", "flute or violin");
    }
  }
  if (n["f0_hz"]) {
    ++kinds;
    HarmonicTone t;
    t.f0_hz = r.positive(n["f0_hz"], where + ".f0_hz", kMaxF0Hz, "Hz");
    if (n["harmonics"]) {
      if (!n["harmonics"].IsSequence() || n["harmonics"].size() == 0)
        r.fail(n["harmonics"], where + ".harmonics", "a list of relative amplitudes");
      t.harmonic_amplitudes.clear();
      for (std::size_t i = 0; i < n["harmonics"].size(); ++i)
        t.harmonic_amplitudes.push_back(
            r.number(n["harmonics"][i], where + ".harmonics[" + std::to_string(i) + "]"));
    }
    if (n["vibrato"]) t.vibrato_depth = r.number(n["vibrato"], where + ".vibrato");
    s.signal = t;
  }
  if (n["wav"]) {
    ++kinds;
    fs::path p = r.text(n["wav"], where + ".wav");
    if (p.is_relative()) p = r.file.parent_path() / p;
    s.signal = WavSignal{p, true};
  }
  if (n["noise"]) {
    ++kinds;
    const auto c = r.text(n["noise"], where + ".noise");
    if (c != "white" && c != "pink") r.fail(n["noise"], where + ".noise", "white or pink");
    s.signal = NoiseSignal{c == "pink" ? NoiseSignal::Color::kPink : NoiseSignal::Color::kWhite};
  }
  if (n["instrument"]) {
    ++kinds;
    s.signal = parseInstrument(r, n["instrument"], where + ".instrument");
  }
  if (n["speech"]) {
    ++kinds;
    s.signal = parseSpeech(r, n["speech"], where + ".speech");
  }
  if (kinds != 1) r.fail(n, where, "exactly one of preset, f0_hz, wav, noise, instrument, speech");
  if (n["level_db_spl"]) {
    s.level_db_spl = r.number(n["level_db_spl"], where + ".level_db_spl");
    if (s.level_db_spl < kMinLevelDbSpl || s.level_db_spl > kMaxLevelDbSpl)
      r.fail(n["level_db_spl"], where + ".level_db_spl",
             fmtNumber(kMinLevelDbSpl) + " to " + fmtNumber(kMaxLevelDbSpl) + " dB SPL");
  }
  return s;
}

ObjectShape parseShape(const Reader& r, const YAML::Node& n, const std::string& where) {
  ObjectShape sh;
  const auto kind = r.text(n["shape"], where + ".shape");
  if (kind == "rectangle") {
    sh.kind = ObjectShape::Kind::kRectangle;
  } else if (kind == "triangle") {
    sh.kind = ObjectShape::Kind::kTriangle;
  } else if (kind == "disc") {
    sh.kind = ObjectShape::Kind::kDisc;
  } else {
    r.fail(n["shape"], where + ".shape", "rectangle, triangle or disc");
  }
  const auto size = n["size_cm"];
  const std::string sf = where + ".size_cm";
  if (!size) r.fail(n, sf, "a size (rectangle: [width, height]; triangle: side; disc: diameter)");
  if (sh.kind == ObjectShape::Kind::kRectangle) {
    if (!size.IsSequence() || size.size() != 2) r.fail(size, sf, "[width, height] in cm");
    sh.width_cm = r.positive(size[0], sf + "[0]");
    sh.height_cm = r.positive(size[1], sf + "[1]");
  } else {
    sh.width_cm = sh.height_cm = r.positive(size, sf);
  }
  if (sh.width_cm > 500 || sh.height_cm > 500) r.fail(size, sf, "at most 500 cm");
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
      sh.rgb = r.vec3(c, cf);
      if (sh.rgb.minCoeff() < 0 || sh.rgb.maxCoeff() > 1) r.fail(c, cf, "[r, g, b] in 0..1");
    }
  }
  return sh;
}

int parseSize(const Reader& r, const YAML::Node& n, const std::string& field, int* h) {
  std::string v = n && n.IsScalar() ? n.as<std::string>() : "";
  if (v.size() > 9) v.clear();  // "4096x4096" at most; longer numbers would overflow %d
  int w = 0;
  char x = 0;
  char extra = 0;
  if (std::sscanf(v.c_str(), "%d%c%d%c", &w, &x, h, &extra) != 3 || x != 'x' || w < 16 || *h < 16 ||
      w > 4096 || *h > 4096)
    r.fail(n, field, "WIDTHxHEIGHT, e.g. 640x480 (16 to 4096 each)");
  return w;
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
  const Reader r{file, overrides};
  YAML::Node root = yaml::load(file, "scenario file");
  if (!overrides.empty() && !root.IsMap()) r.fail(root, "scenario", "a mapping");
  for (const auto& o : overrides) applyOverride(file, root, o);
  r.keys(root, "scenario",
         {"name", "model", "seed", "sensors", "lighting", "audio", "knowledge", "teacher",
          "objects", "timeline", "expect"});
  Scenario s;
  s.file = file;
  s.name = root["name"] ? r.text(root["name"], "name") : file.stem().string();
  s.model = r.text(root["model"], "model");
  if (s.model.is_relative()) s.model = file.parent_path() / s.model;
  std::error_code ec;  // a name the filesystem rejects (too long, ...) is a missing file
  if (!fs::is_regular_file(s.model, ec))
    r.fail(root["model"], "model", "an existing MJCF file: " + s.model.string());
  if (root["seed"]) {
    const double seed = r.number(root["seed"], "seed");
    if (seed < 0 || seed != std::floor(seed) || seed > 9007199254740992.0)  // 2^53
      r.fail(root["seed"], "seed", "a non-negative integer, at most 2^53");
    s.seed = static_cast<std::uint64_t>(seed);
  }
  s.robot.acoustics.seed = s.seed;
  s.robot.camera_seed = s.seed;
  if (const auto n = root["lighting"]) {  // docs/rendering.md, "Lighting"
    r.keys(n, "lighting", {"scale", "rotate_deg", "tint"});
    auto& l = s.robot.lighting;
    if (n["scale"]) l.scale = r.number(n["scale"], "lighting.scale");
    if (n["rotate_deg"]) l.rotate_deg = r.number(n["rotate_deg"], "lighting.rotate_deg");
    if (const auto t = n["tint"]) {
      if (!t.IsSequence() || t.size() != 3) r.fail(t, "lighting.tint", "three factors [r, g, b]");
      for (std::size_t k = 0; k < 3; ++k)
        l.tint[k] = r.number(t[k], "lighting.tint[" + std::to_string(k) + "]");
    }
    if (const auto p = l.check()) r.fail(n[p->field], "lighting." + p->field, p->expected);
  }
  if (const auto n = root["sensors"]) {
    r.keys(n, "sensors",
           {"image", "frame_rate_hz", "quality", "multisamples", "audio_block_s", "camera"});
    if (const auto c = n["camera"]) {  // the sensor model (docs/rendering.md, "Camera model")
      r.keys(c, "sensors.camera", {"exposure", "read_noise", "shot_noise", "exposure_time_s"});
      auto& m = s.robot.camera;
      if (c["exposure"]) m.exposure = r.number(c["exposure"], "sensors.camera.exposure");
      if (c["read_noise"]) m.read_noise = r.number(c["read_noise"], "sensors.camera.read_noise");
      if (c["shot_noise"]) m.shot_noise = r.number(c["shot_noise"], "sensors.camera.shot_noise");
      if (c["exposure_time_s"])
        m.exposure_time_s = r.number(c["exposure_time_s"], "sensors.camera.exposure_time_s");
      if (const auto p = m.check()) r.fail(c[p->field], "sensors.camera." + p->field, p->expected);
    }
    if (n["image"])
      s.robot.image_width = parseSize(r, n["image"], "sensors.image", &s.robot.image_height);
    if (n["frame_rate_hz"])
      s.frame_rate_hz = r.positive(n["frame_rate_hz"], "sensors.frame_rate_hz");
    if (s.frame_rate_hz > 60.0) r.fail(n["frame_rate_hz"], "sensors.frame_rate_hz", "at most 60");
    if (n["audio_block_s"]) {
      s.audio_block_s = r.positive(n["audio_block_s"], "sensors.audio_block_s");
      if (s.audio_block_s > 0.1 || s.audio_block_s < 0.001)
        r.fail(n["audio_block_s"], "sensors.audio_block_s",
               "0.001 to 0.1 s (at least the physics time step)");
    }
    if (n["quality"]) {
      const auto q = r.text(n["quality"], "sensors.quality");
      if (q == "best") {
        s.robot.quality = RenderQuality::best();
      } else if (q != "fast") {
        r.fail(n["quality"], "sensors.quality", "fast or best");
      }
    }
    if (n["multisamples"]) {  // anti-aliasing, as a camera's optics blur a hard edge
      const double m = r.number(n["multisamples"], "sensors.multisamples");
      if (m < 0 || m > 16 || m != std::floor(m))
        r.fail(n["multisamples"], "sensors.multisamples", "an integer 0 to 16");
      s.robot.quality.multisamples = static_cast<int>(m);
    }
  }
  if (const auto n = root["audio"]) {
    r.keys(n, "audio",
           {"self_noise_dbfs", "motor_noise", "head", "room_order", "room", "speed_of_sound"});
    auto& a = s.robot.acoustics;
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
  if (root["knowledge"]) {
    s.knowledge = r.text(root["knowledge"], "knowledge");
    if (s.knowledge.is_relative()) s.knowledge = file.parent_path() / s.knowledge;
    if (!fs::is_regular_file(s.knowledge, ec))
      r.fail(root["knowledge"], "knowledge", "an existing knowledge file: " + s.knowledge.string());
  }
  const auto objects = root["objects"];
  if (!objects || !objects.IsMap() || objects.size() == 0)
    r.fail(objects ? objects : root, "objects",
           "a mapping of object names to {body, position_cm, sound}");
  for (const auto& kv : objects) {
    ScenarioObject o;
    o.name = kv.first.as<std::string>();
    const std::string where = "objects." + o.name;
    r.keys(kv.second, where, {"body", "position_cm", "sound", "shape", "size_cm", "colour"});
    o.body = kv.second["body"] ? r.text(kv.second["body"], where + ".body") : o.name;
    if (kv.second["shape"]) {
      if (kv.second["body"])
        r.fail(kv.second["body"], where + ".body",
               "no body with a shape (the scenario adds the body)");
      o.shape = parseShape(r, kv.second, where);
    } else if (kv.second["size_cm"] || kv.second["colour"]) {
      r.fail(kv.second["size_cm"] ? kv.second["size_cm"] : kv.second["colour"], where,
             "a shape for size_cm and colour");
    }
    o.position_cm = r.vec3(kv.second["position_cm"], where + ".position_cm");
    if (kv.second["sound"]) {
      const YAML::Node sound = kv.second["sound"];
      o.sound = parseSound(r, sound, where + ".sound", o.name, o.body);
      if (sound.IsMap() && sound["directivity"])
        o.sound->directivity =
            parseDirectivity(r, sound["directivity"], where + ".sound.directivity", o.position_cm);
    }
    s.objects.push_back(o);
  }
  if (const auto n = root["teacher"]) {
    if (!n.IsSequence()) r.fail(n, "teacher", "a list of answers {sound_hz|corners, name}");
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string where = "teacher[" + std::to_string(i) + "]";
      r.keys(n[i], where, {"sound_hz", "corners", "name"});
      TeacherAnswer a;
      a.name = r.text(n[i]["name"], where + ".name");
      if (n[i]["sound_hz"] && !n[i]["corners"]) {
        a.kind = TeacherAnswer::Kind::kSound;
        a.f0_hz = r.positive(n[i]["sound_hz"], where + ".sound_hz", kMaxF0Hz, "Hz");
      } else if (n[i]["corners"] && !n[i]["sound_hz"]) {
        a.kind = TeacherAnswer::Kind::kShape;
        const double c = r.number(n[i]["corners"], where + ".corners");
        if (c < 3 || c > 1000 || c != std::floor(c))
          r.fail(n[i]["corners"], where + ".corners", "an integer 3 to 1000");
        a.corners = static_cast<int>(c);
      } else {
        r.fail(n[i], where, "one of sound_hz or corners");
      }
      s.teacher.push_back(a);
    }
  }
  std::map<std::string, Eigen::Vector3d> positions;  // objects as the timeline moves them
  for (const auto& o : s.objects) positions[o.name] = o.position_cm;
  double longest_s = 0.0;
  const auto timeline = root["timeline"];
  if (!timeline || !timeline.IsSequence() || timeline.size() == 0)
    r.fail(timeline ? timeline : root, "timeline", "a list of actions");
  for (std::size_t i = 0; i < timeline.size(); ++i) {
    const auto& n = timeline[i];
    const std::string where = "timeline[" + std::to_string(i) + "]";
    if (!n.IsMap() || n.size() != 1)
      r.fail(n, where, "one action: key, wait, wait_settled, move, play or stop");
    const auto kind = n.begin()->first.as<std::string>();
    const auto v = n.begin()->second;
    const std::string w = where + "." + kind;
    ScenarioAction a;
    a.line = n.Mark().line + 1;
    const auto need_object = [&](const YAML::Node& x, const std::string& field) {
      const auto name = r.text(x, field);
      if (s.object(name) == nullptr) r.fail(x, field, "the name of an object of `objects`");
      return name;
    };
    if (kind == "key") {
      a.kind = ScenarioAction::Kind::kKey;
      a.key = r.text(v, w);
    } else if (kind == "wait") {
      a.kind = ScenarioAction::Kind::kWait;
      a.seconds = r.positive(v, w, kMaxActionS, "s");
    } else if (kind == "wait_settled") {
      a.kind = ScenarioAction::Kind::kWaitSettled;
      a.seconds = 20.0;
      if (v.IsMap()) {
        r.keys(v, w, {"timeout_s", "still_s"});
        if (v["timeout_s"])
          a.seconds = r.positive(v["timeout_s"], w + ".timeout_s", kMaxActionS, "s");
        if (v["still_s"])
          a.min_still_s = r.positive(v["still_s"], w + ".still_s", kMaxActionS, "s");
      } else if (!v.IsNull()) {
        a.seconds = r.positive(v, w, kMaxActionS, "s");
      }
    } else if (kind == "move") {
      a.kind = ScenarioAction::Kind::kMove;
      r.keys(v, w, {"object", "to_cm", "by_cm", "speed_cm_s"});
      a.object = need_object(v["object"], w + ".object");
      if (v["to_cm"] && !v["by_cm"]) {
        a.target_cm = r.vec3(v["to_cm"], w + ".to_cm");
      } else if (v["by_cm"] && !v["to_cm"]) {
        a.target_cm = r.vec3(v["by_cm"], w + ".by_cm");
        a.relative = true;
      } else {
        r.fail(v, w, "one of to_cm or by_cm");
      }
      if (v["speed_cm_s"])
        a.speed_cm_s = r.positive(v["speed_cm_s"], w + ".speed_cm_s", kMaxSpeedCmS, "cm/s");
    } else if (kind == "play" || kind == "stop") {
      a.kind = kind == "play" ? ScenarioAction::Kind::kPlay : ScenarioAction::Kind::kStop;
      a.object = need_object(v, w);
      if (!s.object(a.object)->sound) r.fail(v, w, "an object with a sound");
    } else {
      r.fail(
          n, where,
          "one of the actions key, wait, wait_settled, move, play, stop (unknown '" + kind + "')");
    }
    // The longest the timeline can take: waits, timeouts and moves at their speed.
    Eigen::Vector3d* at = a.object.empty() ? nullptr : &positions.at(a.object);
    if (a.kind == ScenarioAction::Kind::kWait || a.kind == ScenarioAction::Kind::kWaitSettled) {
      longest_s += a.seconds;
    } else if (a.kind == ScenarioAction::Kind::kMove) {
      const Eigen::Vector3d to = a.relative ? *at + a.target_cm : a.target_cm;
      longest_s += (to - *at).norm() / a.speed_cm_s;
      *at = to;
    }
    if (longest_s > kMaxTimelineS)
      r.fail(n, where,
             "a timeline of at most " + fmtNumber(kMaxTimelineS) +
                 " s of simulated time in all (waits, timeouts and moves at their speed)");
    s.timeline.push_back(a);
  }
  if (const auto n = root["expect"]) {
    r.keys(n, "expect", {"focus_sequence", "audio_error_deg", "vision_error_cm", "focus_changes"});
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
        if (s.object(name) == nullptr && !unnamed_sound)
          r.fail(f[i], field, "the name of an object of `objects` or `sound N`");
        s.expect.focus_sequence.push_back(name);
      }
      const auto keys = std::count_if(s.timeline.begin(), s.timeline.end(), [](const auto& a) {
        return a.kind == ScenarioAction::Kind::kKey;
      });
      if (static_cast<std::size_t>(keys) != s.expect.focus_sequence.size())
        r.fail(f, "expect.focus_sequence",
               "one name per `key` of the timeline (" + std::to_string(keys) + ")");
    }
    if (n["audio_error_deg"])
      s.expect.audio_error_deg = r.positive(n["audio_error_deg"], "expect.audio_error_deg");
    if (n["vision_error_cm"])
      s.expect.vision_error_cm = r.positive(n["vision_error_cm"], "expect.vision_error_cm");
    if (n["focus_changes"]) {
      const double c = r.number(n["focus_changes"], "expect.focus_changes");
      if (c < 0 || c > 10000 || c != std::floor(c))
        r.fail(n["focus_changes"], "expect.focus_changes", "an integer 0 to 10000");
      s.expect.focus_changes = static_cast<int>(c);
    }
  }
  return s;
}

const ScenarioObject* Scenario::object(const std::string& name) const {
  const auto it = std::find_if(objects.begin(), objects.end(),
                               [&](const ScenarioObject& o) { return o.name == name; });
  return it == objects.end() ? nullptr : &*it;
}

std::string SceneModel::generatedBodies(const Scenario& scenario) {
  std::string assets;
  std::string bodies;
  char b[512];
  for (const auto& o : scenario.objects) {
    if (!o.shape) continue;
    const auto& sh = *o.shape;
    const double w = sh.width_cm / 100.0;
    const double h = sh.height_cm / 100.0;
    std::snprintf(b, sizeof(b), "rgba=\"%.4f %.4f %.4f 1\"", sh.rgb.x(), sh.rgb.y(), sh.rgb.z());
    const std::string rgba = b;
    std::string geom;
    switch (sh.kind) {
      case ObjectShape::Kind::kRectangle:
        std::snprintf(b, sizeof(b), "<geom type=\"box\" size=\"0.005 %.6f %.6f\"", w / 2, h / 2);
        geom = b;
        break;
      case ObjectShape::Kind::kTriangle: {
        // Equilateral, apex up, centroid at the body's origin, in the plate's y-z plane.
        const double top = w / std::sqrt(3.0);
        const double bottom = -w / (2.0 * std::sqrt(3.0));
        std::string v;
        for (const double x : {-0.005, 0.005}) {
          std::snprintf(b, sizeof(b), "%.6f 0 %.6f  %.6f %.6f %.6f  %.6f %.6f %.6f  ", x, top, x,
                        -w / 2, bottom, x, w / 2, bottom);
          v += b;
        }
        assets += "    <mesh name=\"avsa_shape_" + o.name + "\" vertex=\"" + v + "\"/>\n";
        geom = "<geom type=\"mesh\" mesh=\"avsa_shape_" + o.name + "\"";
        break;
      }
      case ObjectShape::Kind::kDisc:
        // A cylinder's axis is its z: turned onto world x, the disc faces the robot.
        std::snprintf(
            b, sizeof(b),
            "<geom type=\"cylinder\" size=\"%.6f 0.005\" quat=\"0.70710678 0 0.70710678 0\"",
            w / 2);
        geom = b;
        break;
    }
    bodies += "    <body name=\"" + o.body + "\" mocap=\"true\">\n      " + geom + " " + rgba +
              " contype=\"0\" conaffinity=\"0\"/>\n    </body>\n";
  }
  if (bodies.empty()) return "";
  std::string out = "  <!-- added by the scenario " + scenario.file.filename().string() + " -->\n";
  if (!assets.empty()) out += "  <asset>\n" + assets + "  </asset>\n";
  return out + "  <worldbody>\n" + bodies + "  </worldbody>\n";
}

SceneModel::SceneModel(const Scenario& scenario) : path_(scenario.model) {
  const std::string added = generatedBodies(scenario);
  if (added.empty()) return;
  std::ifstream in(scenario.model);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto end = text.rfind("</mujoco>");
  if (!in || end == std::string::npos)
    throw Error(scenario.model.string() +
                ": not an MJCF file (no </mujoco>) to add the objects to");
  static std::atomic<int> counter{0};
  dir_ = fs::temp_directory_path() /
         ("avsa_scene_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  fs::remove_all(dir_);
  fs::copy(scenario.model.parent_path(), dir_, fs::copy_options::recursive);
  path_ = dir_ / ("avsa_scene_" + scenario.model.filename().string());
  std::ofstream(path_) << text.substr(0, end) << added << text.substr(end);
}

SceneModel::~SceneModel() {
  if (dir_.empty()) return;
  std::error_code ec;
  fs::remove_all(dir_, ec);
}

std::vector<SoundSource> ScenarioPlayer::sounds(const Scenario& scenario) {
  std::vector<SoundSource> out;
  for (const auto& o : scenario.objects) {
    if (o.sound) out.push_back(*o.sound);
  }
  return out;
}

ScenarioPlayer::ScenarioPlayer(const Scenario& scenario, SimRobot& robot)
    : scenario_(scenario), robot_(robot) {
  auto& w = robot_.world();
  for (const auto& o : scenario_.objects) {
    try {
      w.setMocapPose(o.body, w.reportFrame().toWorldFromCm(o.position_cm));
    } catch (const Error& e) {
      throw Error(scenario_.file.string() + ": objects." + o.name + ".body: " + e.what());
    }
    playing_[o.name] = false;
  }
  robot_.acoustics().capture(w);
}

std::optional<std::string> ScenarioPlayer::takeKey() {
  auto k = std::move(new_key_);
  new_key_.reset();
  return k;
}

Eigen::Vector3d ScenarioPlayer::objectWorld(const std::string& name) const {
  const auto* o = scenario_.object(name);
  if (o == nullptr) throw Error("scenario: no object named '" + name + "'");
  return robot_.world().bodyPose(o->body).translation();
}

bool ScenarioPlayer::playing(const std::string& name) const {
  const auto it = playing_.find(name);
  return it != playing_.end() && it->second;
}

void ScenarioPlayer::update() {
  const double t = robot_.now();
  while (!finished()) {
    const auto& a = scenario_.timeline[next_];
    if (action_start_ < 0.0) {
      action_start_ = t;
      if (a.kind == ScenarioAction::Kind::kMove) move_from_ = objectWorld(a.object);
    }
    if (!step(a, t)) return;
    ++next_;
    action_start_ = -1.0;
    still_since_ = -1.0;
  }
}

bool ScenarioPlayer::step(const ScenarioAction& a, double t) {
  auto& w = robot_.world();
  const double elapsed = t - action_start_;
  switch (a.kind) {
    case ScenarioAction::Kind::kKey:
      keys_.emplace_back(a.key, t);
      new_key_ = a.key;
      return true;
    case ScenarioAction::Kind::kWait:
      return elapsed >= a.seconds - 1e-9;
    case ScenarioAction::Kind::kWaitSettled:
      if (w.isMoving()) {
        still_since_ = -1.0;
      } else if (still_since_ < 0.0) {
        still_since_ = t;
      }
      if (elapsed >= a.seconds) return true;  // timeout: the timeline goes on
      return still_since_ >= 0.0 && t - still_since_ >= a.min_still_s - 1e-9;
    case ScenarioAction::Kind::kMove: {
      const auto& rf = w.reportFrame();
      const Eigen::Vector3d target =
          a.relative
              ? Eigen::Vector3d(move_from_ + rf.worldFromReportRotation() * a.target_cm / 100.0)
              : rf.toWorldFromCm(a.target_cm);
      const double dist = (target - move_from_).norm();
      const double s = dist > 0.0 ? std::min(1.0, elapsed * a.speed_cm_s / 100.0 / dist) : 1.0;
      w.setMocapPose(scenario_.object(a.object)->body, move_from_ + s * (target - move_from_));
      return s >= 1.0;
    }
    case ScenarioAction::Kind::kPlay:
    case ScenarioAction::Kind::kStop: {
      const bool on = a.kind == ScenarioAction::Kind::kPlay;
      robot_.acoustics().setSourceActive(a.object, on, t);
      playing_[a.object] = on;
      return true;
    }
  }
  return true;
}

}  // namespace avsa::sim
