// The scenario file's sounds (tones, noise, WAV files, instruments, speech, directivity) and
// rooms (docs/scenario-format.md, "audio" and "objects.NAME.sound").
#include <charconv>
#include <cmath>
#include <map>

#include "avsa/common/error.hpp"
#include "avsa/robot/frames.hpp"
#include "avsa/sim/scenario.hpp"
#include "scenario_fields.hpp"

namespace avsa::sim::scenario_fields {

namespace fs = std::filesystem;

namespace {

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
  r.keys(n, where,
         {"program", "soundfont", "notes", "midi", "vibrato_cents", "vibrato_rate_hz", "loop"});
  if (n["loop"]) in.loop = r.boolean(n["loop"], where + ".loop");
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
    if (f.is_relative()) f = r.file().parent_path() / f;
    std::error_code ec;
    if (!fs::is_regular_file(f, ec)) r.fail(v, field, "an existing file (" + f.string() + ")");
    return f;
  };
  if (n["soundfont"]) in.soundfont = file(n["soundfont"], where + ".soundfont");
  if (n["midi"]) {
    in.midi = file(n["midi"], where + ".midi");
    // Its length before anything is rendered: a rendered sound is held whole.
    const double length = [&] {
      try {
        return midiPlayingTimeS(in.midi, "the file");
      } catch (const Error& e) {
        throw Error(r.where(n["midi"], where + ".midi") + ": " + e.what());
      }
    }();
    if (length > kMaxRenderedSoundS)
      r.fail(n["midi"], where + ".midi",
             "a MIDI file that plays at most 600 s (a rendered sound is held whole: "
             "docs/acoustics.md)");
  }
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
        if (!(note.start_s >= 0.0 && note.start_s < kMaxRenderedSoundS))
          r.fail(m["start_s"], f + ".start_s", "0 to 600 s (a rendered sound is held whole)");
      }
      if (m["duration_s"])
        note.duration_s = r.positive(m["duration_s"], f + ".duration_s", 600.0, "s");
      if (note.start_s + note.duration_s > kMaxRenderedSoundS)
        r.fail(m["duration_s"] ? m["duration_s"] : m, f + ".duration_s",
               "a note that ends by 600 s (a rendered sound is held whole)");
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
    if (sp.text.empty() || sp.text.size() > kMaxSpeechCharacters)
      r.fail(n, where,
             "1 to " + std::to_string(kMaxSpeechCharacters) +
                 " characters (about 10 minutes of speech; a rendered sound is held whole)");
    return sp;
  }
  r.keys(n, where, {"text", "voice", "pitch", "range", "words_per_minute", "pause_s", "loop"});
  sp.text = r.text(n["text"], where + ".text");
  if (sp.text.empty() || sp.text.size() > kMaxSpeechCharacters)
    r.fail(n["text"], where + ".text",
           "1 to " + std::to_string(kMaxSpeechCharacters) +
               " characters (about 10 minutes of speech; a rendered sound is held whole)");
  if (n["loop"]) sp.loop = r.boolean(n["loop"], where + ".loop");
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

}  // namespace

/// audio.room (docs/scenario-format.md; `at` names it in messages): the shoebox in the world frame
/// (metres, the model's frame), its order, absorption per surface and band, air and late tail.
/// Defaults: the flute/violin room, order 12, absorption 0.3, air at 20 C and 50 %, the tail on.
RoomConfig parseRoom(const Reader& r, const YAML::Node& n, const std::string& at) {
  r.keys(n, at,
         {"world_min_m", "world_max_m", "max_order", "absorption", "air", "late_tail",
          "update_distance_m"});
  RoomConfig room;
  room.where = r.where(n, at);
  room.enabled = true;
  room.max_order = 12;
  room.air.enabled = true;
  room.late_tail = true;
  const auto corner = [&](const char* key, Eigen::Vector3d& out) {
    const std::string field = at + "." + key;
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
      r.fail(n["world_max_m"] ? n["world_max_m"] : n, at + ".world_max_m",
             "a corner above world_min_m on every axis");
  }
  if (n["max_order"]) {
    const double o = r.number(n["max_order"], at + ".max_order");
    if (o < 0 || o > RoomConfig::kMaxOrder || o != std::floor(o))
      r.fail(n["max_order"], at + ".max_order",
             "an integer 0 to " + std::to_string(RoomConfig::kMaxOrder));
    room.max_order = static_cast<int>(o);
  }
  room.absorption = RoomConfig::uniformAbsorption(0.3);
  if (const YAML::Node ab = n["absorption"]) {
    if (ab.IsMap()) {
      static const std::array<const char*, 6> kSurfaces = {"x_min", "x_max", "y_min",
                                                           "y_max", "floor", "ceiling"};
      r.keys(ab, at + ".absorption",
             {"x_min", "x_max", "y_min", "y_max", "floor", "ceiling", "walls"});
      for (std::size_t w = 0; w < 6; ++w) {
        const std::string field = at + ".absorption." + kSurfaces[w];
        if (ab[kSurfaces[w]]) {
          room.absorption[w] = parseBands(r, ab[kSurfaces[w]], field);
        } else if (w < 4 && ab["walls"]) {
          room.absorption[w] = parseBands(r, ab["walls"], at + ".absorption.walls");
        } else {
          r.fail(ab, field,
                 std::string("an absorption for every surface (") + kSurfaces[w] +
                     (w < 4 ? " or walls" : "") + " is missing)");
        }
      }
    } else {
      room.absorption.fill(parseBands(r, ab, at + ".absorption"));
    }
  }
  if (const YAML::Node air = n["air"]) {
    if (air.IsMap()) {
      r.keys(air, at + ".air", {"temperature_c", "humidity_percent", "pressure_kpa"});
      const auto value = [&](const char* key, double lo, double hi, const char* unit, double& out) {
        if (!air[key]) return;
        const std::string field = std::string(at + ".air.") + key;
        const double v = r.number(air[key], field);
        if (!(v >= lo && v <= hi))
          r.fail(air[key], field, fmtNumber(lo) + " to " + fmtNumber(hi) + " " + unit);
        out = v;
      };
      value("temperature_c", -50.0, 60.0, "degrees C", room.air.temperature_c);
      value("humidity_percent", 0.0, 100.0, "%", room.air.humidity_percent);
      value("pressure_kpa", 10.0, 200.0, "kPa", room.air.pressure_kpa);
    } else {
      room.air.enabled = r.boolean(air, at + ".air");
    }
  }
  if (n["late_tail"]) room.late_tail = r.boolean(n["late_tail"], at + ".late_tail");
  if (n["update_distance_m"])
    room.update_distance_m =
        r.positive(n["update_distance_m"], at + ".update_distance_m", 1.0, "m");
  return room;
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
    facing = vec3(r, n["facing"], where + ".facing");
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
  s.where = r.where(n, where);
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
    s.signal = t;
  }
  // A tone's partials and vibrato, a preset's included (they replace the preset's own).
  if (auto* tone = std::get_if<HarmonicTone>(&s.signal); tone && (n["preset"] || n["f0_hz"])) {
    HarmonicTone& t = *tone;
    if (n["harmonics"]) {
      if (!n["harmonics"].IsSequence() || n["harmonics"].size() == 0)
        r.fail(n["harmonics"], where + ".harmonics", "a list of relative amplitudes");
      t.harmonic_amplitudes.clear();
      for (std::size_t i = 0; i < n["harmonics"].size(); ++i)
        t.harmonic_amplitudes.push_back(
            r.number(n["harmonics"][i], where + ".harmonics[" + std::to_string(i) + "]"));
    }
    if (n["vibrato"]) {
      t.vibrato_depth = r.number(n["vibrato"], where + ".vibrato");
      if (!(t.vibrato_depth >= 0.0 && t.vibrato_depth < HarmonicTone::kMaxVibratoDepth))
        r.fail(n["vibrato"], where + ".vibrato",
               "a relative depth 0 <= depth < 0.5 (0.005 is +-0.5 %)");
    }
  } else if (n["harmonics"] || n["vibrato"]) {
    const char* key = n["harmonics"] ? "harmonics" : "vibrato";
    r.fail(n[key], where + "." + key, "a tone's (preset or f0_hz beside it)");
  }
  if (n["wav"]) {
    ++kinds;
    fs::path p = r.text(n["wav"], where + ".wav");
    if (p.is_relative()) p = r.file().parent_path() / p;
    std::error_code ec;
    if (!fs::is_regular_file(p, ec))
      r.fail(n["wav"], where + ".wav", "an existing file (" + p.string() + ")");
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

}  // namespace avsa::sim::scenario_fields

namespace avsa::sim {

RoomConfig loadRoomFile(const std::filesystem::path& file) {
  const YAML::Node n = yaml::load(file, "room file");
  const yaml::Reader r(file);
  if (!n.IsMap()) r.fail(n, "room", "a mapping of the room's fields (docs/acoustics.md)");
  return scenario_fields::parseRoom(r, n, "room");
}

}  // namespace avsa::sim
