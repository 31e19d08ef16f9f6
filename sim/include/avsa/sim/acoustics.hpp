#pragma once
// Synthetic acoustics of the simulated scene: sound sources attached to bodies, propagation to
// the robot's four microphones (delay, 1/r, rigid-sphere head, head cover), motor noise, stopper
// bursts, an optional shoebox room and microphone self-noise (docs/acoustics.md
// documents the models and their measured accuracy).
//
// Lockstep use: after each World step call capture(world, hits); render(frames) then produces
// the next `frames` samples. Geometry between snapshots is interpolated linearly on a 1 ms
// control grid aligned to the session's sample clock, so the samples do not depend on how the
// output is cut into blocks as long as the snapshots cover the rendered span (after the last
// snapshot the geometry is held).
#include <array>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Core>

#include "avsa/robot/types.hpp"
#include "avsa/sim/world.hpp"

namespace avsa::sim {

/// Centre frequencies (Hz) of the octave bands in which the room's surfaces and the air absorb.
inline constexpr std::array<double, 7> kOctaveBandsHz = {125, 250, 500, 1000, 2000, 4000, 8000};
/// One value per octave band of kOctaveBandsHz.
using OctaveBands = std::array<double, kOctaveBandsHz.size()>;

/// A harmonic tone: partial h (1-based) has frequency h f0 (1 + vibrato) and relative amplitude
/// harmonic_amplitudes[h - 1]; partials at or above 20 kHz are dropped.
struct HarmonicTone {
  double f0_hz = 440.0;
  std::vector<double> harmonic_amplitudes = {1.0};
  double vibrato_depth = 0.0;  ///< relative frequency deviation, e.g. 0.005 = +-0.5 %
  double vibrato_rate_hz = 5.0;
  /// vibrato_depth is below this (at 0.5 the frequency would reach half and 1.5 times f0).
  static constexpr double kMaxVibratoDepth = 0.5;

  /// Flute-like 525 Hz (Sect. 8.1): strong fundamental, few weak harmonics.
  static HarmonicTone flute();
  /// Violin-like 262 Hz (Sect. 8.1): rich harmonic series falling off as 1/h.
  static HarmonicTone violin();
};

/// A mono (or mixed-down) 48 kHz WAV file, read with libsndfile.
struct WavSignal {
  std::filesystem::path path;
  bool loop = true;
};

struct NoiseSignal {
  enum class Color { kWhite, kPink };
  Color color = Color::kWhite;
};

/// One note of an InstrumentSignal.
struct InstrumentNote {
  double start_s = 0.0;
  double duration_s = 1.0;
  int key = 69;        ///< MIDI key number (69 = A4, 440 Hz; 60 = C4)
  int velocity = 100;  ///< 1..127
};

/// The General MIDI SoundFont of Debian's timgm6mb-soundfont package (6 MB).
inline constexpr const char* kDefaultSoundfont = "/usr/share/sounds/sf2/TimGM6mb.sf2";

/// A General MIDI instrument rendered from a SoundFont by FluidSynth, dry (no chorus or reverb:
/// the room adds those), from a note list or a standard MIDI file; vibrato by pitch bend.
struct InstrumentSignal {
  std::filesystem::path soundfont = kDefaultSoundfont;
  int program = 40;  ///< GM program, 0-based (40 violin, 73 flute, 0 piano)
  std::vector<InstrumentNote> notes;
  std::filesystem::path midi;  ///< a standard MIDI file instead of `notes` (every channel)
  double vibrato_cents = 0.0;  ///< peak pitch deviation of the note-list notes
  double vibrato_rate_hz = 5.5;
  bool loop = true;  ///< repeat after the last note has died away
};

/// Speech synthesised by eSpeak NG (its formant voices, resampled to 48 kHz).
struct SpeechSignal {
  std::string text;
  std::string voice = "en";  ///< an eSpeak NG voice or language name
  int pitch = 50;            ///< eSpeak's base pitch, 0..100 (50: about 120 Hz for "en")
  int range = 50;            ///< pitch range, 0 (monotone) .. 100
  int words_per_minute = 160;
  double pause_s = 0.5;  ///< silence after the text, before it repeats
  bool loop = true;
};

using SourceSignal =
    std::variant<HarmonicTone, WavSignal, NoiseSignal, InstrumentSignal, SpeechSignal>;

/// A rendered sound: 48 kHz mono samples and their active level.
struct RenderedSound {
  std::vector<float> samples;
  /// RMS over the 10 ms frames within 40 dB of the loudest (the pauses between notes or words
  /// do not lower a source's level_db_spl; a simplified ITU-T P.56 active level).
  double active_rms = 0.0;
};

/// A rendered sound is held whole for the run (4 bytes a sample at 48 kHz: 11.5 MB a minute), so
/// its length is bounded: an instrument's notes end, and a MIDI file plays, within this many
/// seconds; speech text has at most kMaxSpeechCharacters (about 10 minutes at 160 words a
/// minute) and its sound at most this long. 600 s is 115 MB.
inline constexpr double kMaxRenderedSoundS = 600.0;
inline constexpr std::size_t kMaxSpeechCharacters = 10000;

/// An instrument (FluidSynth) or speech (eSpeak NG) as a 48 kHz signal. Deterministic. Throws
/// avsa::Error naming `where` and the field on bad input (a missing SoundFont or MIDI file, an
/// unknown voice, out-of-range numbers, a silent result, a sound longer than
/// kMaxRenderedSoundS). Polls checkInterrupt() at least every 0.1 s of the sound it renders.
[[nodiscard]] RenderedSound renderInstrument(const InstrumentSignal& signal,
                                             const std::string& where);
[[nodiscard]] RenderedSound renderSpeech(const SpeechSignal& signal, const std::string& where);
/// How long a standard MIDI file plays (s), from its events and tempo map alone (the last
/// event of the longest track; SMPTE time, format 2's patterns one after another), before
/// FluidSynth renders anything: the bound of a rendered sound is checked without the sound.
/// Throws avsa::Error naming `where` for a file that is not a standard MIDI file (a missing or
/// short header, a truncated track, an event without a status).
[[nodiscard]] double midiPlayingTimeS(const std::filesystem::path& midi, const std::string& where);

/// How a source radiates: first-order patterns g = 1 - a (1 - cos theta), theta the angle
/// between the direction of emission and the source's facing axis, a per octave band (at band
/// centres; the direct path's response between them is smooth). g is 1 on the axis.
struct Directivity {
  enum class Pattern {
    kOmni,           ///< a = 0
    kCardioid,       ///< a = 0.5: 0 behind, -6 dB to the side
    kSupercardioid,  ///< a = 0.63: -12 dB behind, -8.6 dB to the side
    /// Like measured instruments (bowed strings, brass): omni at 125 Hz narrowing with
    /// frequency, a = 0, 0.05, 0.15, 0.3, 0.45, 0.55, 0.6 at 125 Hz .. 8 kHz.
    kInstrument,
  };
  Pattern pattern = Pattern::kOmni;
  Eigen::Vector3d facing_world = Eigen::Vector3d::UnitX();  ///< unit axis of the main lobe

  [[nodiscard]] OctaveBands alpha() const;
  /// Whether a differs between bands (the direct path then needs a filter).
  [[nodiscard]] bool frequencyDependent() const { return pattern == Pattern::kInstrument; }
  /// g in band b for an emission direction at cos theta from the axis.
  [[nodiscard]] double gain(std::size_t band, double cos_theta) const;
};

/// A sound source attached to a scene body. Its level is the RMS free-field sound pressure level
/// at 1 m (dB SPL); AcousticConfig::full_scale_db_spl maps it to dBFS.
struct SoundSource {
  std::string name;
  std::string body;
  /// Where it was given ("FILE:LINE: objects.NAME.sound"); empty for a source built in code.
  std::string where;
  /// How messages name it: `where`, or "source 'NAME'".
  [[nodiscard]] std::string label() const {
    return where.empty() ? "source '" + name + "'" : where;
  }
  SourceSignal signal = HarmonicTone{};
  double level_db_spl = 80.0;
  double start_s = 0.0;  ///< plays from start_s to stop_s (scheduled on/off can be added)
  double stop_s = std::numeric_limits<double>::infinity();
  double attack_s = 0.02;   ///< raised-cosine onset ramp
  double release_s = 0.05;  ///< raised-cosine offset ramp
  Directivity directivity;  ///< level_db_spl holds on its axis
};

enum class HeadModel { kNone, kSphere };

/// Air absorption by ISO 9613-1 (off: the air is lossless).
struct AirAbsorption {
  bool enabled = false;
  double temperature_c = 20.0;
  double humidity_percent = 50.0;
  double pressure_kpa = 101.325;
};

/// Pure-tone attenuation of air (ISO 9613-1:1993, Eq. (3) to (5)), dB per metre.
[[nodiscard]] double airAbsorptionDbPerM(double f_hz, const AirAbsorption& air);

/// A shoebox room (axis-aligned, world frame): Allen and Berkley image sources up to max_order
/// and, optionally, a stochastic late tail matched to their decay (docs/acoustics.md, "Room").
struct RoomConfig {
  static constexpr int kMaxOrder = 20;
  bool enabled = false;
  Eigen::Vector3d min_corner{-4.0, -3.5, 0.0};
  Eigen::Vector3d max_corner{3.5, 3.5, 3.0};
  int max_order = 3;
  /// Energy absorption per surface (-x, +x, -y, +y, floor (-z), ceiling (+z)) per octave band.
  std::array<OctaveBands, 6> absorption = uniformAbsorption(0.3);
  AirAbsorption air;
  /// Continue the image sources with a noise tail that decays as they do (else the response
  /// ends where the image sources of max_order stop being complete).
  bool late_tail = false;
  /// The reflections are recomputed when a source or a microphone has moved this far since
  /// they were last computed (they cross-fade over 5.3 ms).
  double update_distance_m = 0.005;
  /// Where the room was given ("FILE:LINE: audio.room"), for messages about what it holds.
  std::string where = "acoustics: room";

  [[nodiscard]] static std::array<OctaveBands, 6> uniformAbsorption(double alpha);
  /// Area-weighted mean absorption of band b (Eyring's alpha bar).
  [[nodiscard]] double meanAbsorption(std::size_t band) const;
  [[nodiscard]] double volume() const;
  [[nodiscard]] double surfaceArea() const;
};

/// Eyring's reverberation time of the room in band b (s): 24 ln(10) V / (c (-S ln(1 - alpha
/// bar) + 4 m V)), m the air's energy attenuation per metre (0 when the air is lossless).
[[nodiscard]] double eyringRt60(const RoomConfig& room, std::size_t band, double speed_of_sound);
/// Arau-Puchades' reverberation time (Acustica 65, 1988) in band b (s): the product over the
/// three pairs of opposite surfaces of Eyring's time with the pair's mean absorption, each to
/// the power of the pair's share of the surface area. Eyring's when every surface absorbs
/// alike; longer when the absorption sits on some surfaces (a carpet and an absorbing ceiling
/// between hard walls), as measured rooms are.
[[nodiscard]] double arauPuchadesRt60(const RoomConfig& room, std::size_t band,
                                      double speed_of_sound);

struct MotorNoiseConfig {
  bool enabled = true;
  /// RMS level (dB SPL) at 0.1 m from a motor running at its joint's speed limit; scales with
  /// speed (20 log10 of speed / limit) and is zero while the joint is still.
  std::array<double, robot::kJointCount> level_db_spl{95, 90, 90, 86, 80, 80, 80, 80};
  double tone_hz_per_rad_s = 1200.0;  ///< tone fundamental per joint speed (gear x commutation)
  double tone_power_fraction = 0.3;   ///< share of the motor's power in its tones
  double broadband_center_hz = 2500.0;
  double burst_level_db_spl = 90.0;  ///< stopper burst RMS at 0.1 m for a hit at the speed limit
  double burst_decay_s = 0.006;
};

struct AcousticConfig {
  double speed_of_sound = 340.0;
  HeadModel head = HeadModel::kSphere;
  /// Cover transmission loss TL(f) = cover_tl_db + 10 log10(1 + (f / cover_tl_corner_hz)^2):
  /// flat below the corner, mass-law-like 6 dB/octave above it.
  double cover_tl_db = 15.0;
  double cover_tl_corner_hz = 2000.0;
  double full_scale_db_spl = 100.0;  ///< RMS level that maps to 0 dBFS RMS
  double self_noise_dbfs = -60.0;    ///< RMS, independent per channel; -inf disables
  std::uint64_t seed = 1;
  MotorNoiseConfig motors;
  RoomConfig room;

  /// Expected cover transmission loss (dB) at f.
  [[nodiscard]] double coverLossDb(double f_hz) const;
};

class AcousticPropagator {
 public:
  /// Validates the configuration against `world` (bodies, microphone sites, head) and loads
  /// WAV files. Throws avsa::Error naming the source and field on bad input.
  AcousticPropagator(const World& world, AcousticConfig config, std::vector<SoundSource> sources);
  ~AcousticPropagator();
  AcousticPropagator(AcousticPropagator&&) noexcept;
  AcousticPropagator& operator=(AcousticPropagator&&) noexcept;

  /// Records the geometry (sources, microphones, motors) and joint speeds at world.time(), and
  /// the stopper hits since the previous capture.
  void capture(const World& world, std::span<const StopperHit> hits = {});
  /// The next `frames` samples of the four channels.
  robot::AudioBlock render(std::size_t frames);

  /// Switches a source on or off at time t (seconds; not before the next unrendered sample).
  void setSourceActive(std::string_view name, bool active, double t);
  /// When a source sounds, in emission time (seconds), within [from_s, to_s): tones and noise
  /// while switched on; WAVs, instruments and speech where their 5 ms windows reach 40 dB below
  /// their loudest (docs/acoustics.md, "Truth of every sound"). Throws for an unknown source.
  [[nodiscard]] std::vector<std::pair<double, double>> emissionSegments(std::string_view name,
                                                                        double from_s,
                                                                        double to_s) const;

  [[nodiscard]] std::int64_t nextSample() const;
  [[nodiscard]] const AcousticConfig& config() const;
  [[nodiscard]] const std::vector<SoundSource>& sources() const;
  /// Samples clipped at +-1 so far (each channel counted).
  [[nodiscard]] std::int64_t clippedSamples() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Converts dB SPL to a linear RMS amplitude in full-scale units.
[[nodiscard]] double splToAmplitude(double db_spl, double full_scale_db_spl);

}  // namespace avsa::sim
