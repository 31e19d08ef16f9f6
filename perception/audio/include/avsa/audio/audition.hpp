#pragma once
// Audition (Sect. 3.4 and 7 of the paper): streaming STFT of the four channels, motor-noise
// cancellation (burst heuristic and an adaptive filter on the internal microphones), peak
// extraction with interpolation (Eq. 14 to 16), harmonic pitch grouping and tracking, direction
// by auditory epipolar geometry (Eq. 17, 18), onset and offset events. docs/audition.md derives
// and documents the formulas.
#include <array>
#include <complex>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "avsa/robot/types.hpp"

namespace avsa::audio {

enum class HeadGeometry { kNone, kSphere };

struct AuditionParameters {
  int fft_size = 1024;  ///< Sect. 7: 1024 points at 48 kHz
  int hop = 360;        ///< 7.5 ms
  double speed_of_sound = 340.0;
  double mic_spacing = 0.18;  ///< b (m), the model's external microphone spacing
  HeadGeometry head = HeadGeometry::kSphere;
  double head_radius = 0.09;  ///< sphere radius (m) for HeadGeometry::kSphere
  double peak_snr_db = 12.0;  ///< a peak must exceed the noise floor by this
  double min_f0_hz = 80.0;
  double max_f0_hz = 1200.0;
  double max_harmonic_hz = 6000.0;
  double harmonic_tolerance = 0.03;  ///< relative frequency tolerance of a harmonic
  int min_harmonics = 2;
  bool noise_cancellation = true;  ///< adaptive filter (NLMS per subband) while motors run
  double nlms_step = 0.05;
  bool burst_heuristic = true;             ///< Sect. 7.1's three-condition rule
  double burst_internal_excess_db = 15.0;  ///< "much stronger": internal over external
  double burst_strong_db = 30.0;           ///< "strong power (30 dB)" above the quiet floor
  double quiet_floor_dbfs = -60.0;         ///< internal channels' self-noise until learned (RMS)
  int burst_adjacent_subbands = 20;        ///< "twenty adjacent subbands"
  double track_gap_s = 0.04;               ///< a pitch missing longer than this ends its track
  /// ... unless motors run or a pitch an octave or a twelfth below sounds (it may be masked):
  /// then it ends after this long.
  double track_hold_s = 0.5;
  double min_track_s = 0.05;  ///< shorter tracks are dropped (no events)
  bool spectrum = true;       ///< fill AnalysisFrame::power_db (the spectrogram's; else empty)
  /// Sounds without pitch (noise, claps): SRP-PHAT on the external pair over this band, where
  /// subbands rise this far above the background of the first broadband_learn_s.
  bool broadband = true;
  double broadband_min_hz = 300.0;
  double broadband_max_hz = 6000.0;  ///< at most max_harmonic_hz (the sphere's delay table)
  double broadband_active_db = 10.0;
  double broadband_learn_s = 0.3;
  double broadband_gap_s = 0.05;  ///< inactive this long: the sound has ended
  void validate() const;
};

/// One interpolated spectral peak of the external pair.
struct Peak {
  double f_hz = 0.0;
  double amplitude = 0.0;   ///< sinusoid amplitude, full-scale units (mean of the two channels)
  double phase_left = 0.0;  ///< Eq. (15), radians, at the frame's start
  double phase_right = 0.0;
  double level_left = 0.0;  ///< amplitude on each channel
  double level_right = 0.0;
  /// The spectra at the local maximum's bin, uninterpolated: linear in the sources, so that
  /// two sounds sharing the peak can be told apart (the interpolation is not linear).
  int bin = 0;
  std::complex<double> bin_left;
  std::complex<double> bin_right;
};

/// Direction of one pitch in one frame.
struct Direction {
  double h_alpha_deg = 0.0;  ///< azimuth in the head frame, positive right (docs/architecture.md)
  double theta_deg = 90.0;   ///< Eq. (18)'s theta: 0 = right ear axis, 90 = ahead
  double confidence = 0.0;   ///< 0..1: agreement of the harmonics' IPDs with the direction
  int harmonics_used = 0;
};

/// A pitch in one frame: fundamental and the peaks of its harmonics.
struct FramePitch {
  double f0_hz = 0.0;
  std::vector<int> harmonic_numbers;
  std::vector<Peak> harmonics;
  bool fundamental_present = false;
  std::optional<Direction> direction;
};

struct AnalysisFrame {
  double t = 0.0;  ///< centre of the analysis window, seconds on the session clock
  std::vector<Peak> peaks;
  std::vector<FramePitch> pitches;
  int burst_subbands = 0;     ///< subbands ignored by the burst heuristic
  std::vector<bool> ignored;  ///< per subband: ignored by the burst heuristic
  bool motors_active = false;
  std::vector<float> power_db;  ///< external power spectrum (dBFS), for the spectrogram; empty
                                ///< when AuditionParameters::spectrum is off
  std::optional<double> head_yaw_deg;     ///< the head's yaw (positive left) when fed, if given
  bool broadband_active = false;          ///< a sound without pitch is heard in this frame
  bool broadband_rising = false;          ///< ... and its energy rose (one may begin here)
  std::optional<double> broadband_h_deg;  ///< ... from this azimuth (SRP-PHAT)
};

/// A pitch followed over frames: a sound.
struct PitchTrack {
  int id = 0;
  double f0_hz = 0.0;                 ///< mean fundamental (0: a sound without pitch)
  bool broadband = false;             ///< a sound without pitch (noise, a clap)
  std::vector<int> harmonic_numbers;  ///< harmonics seen in at least a third of its frames
  double onset_s = 0.0;
  double offset_s = 0.0;
  double h_alpha_deg = 0.0;  ///< confidence-weighted mean direction
  double confidence = 0.0;
  bool ended = false;
  std::vector<std::pair<double, double>> direction_track;  ///< (t, h_alpha) per frame
  /// Fed with the head's yaw: each sample also in the world (report) frame, h_alpha - yaw, so
  /// that the direction means one place while the head turns, and their weighted mean.
  std::vector<std::pair<double, double>> world_direction_track;
  std::optional<double> azimuth_world_deg;
};

struct AudioEvent {
  enum class Type { kOnset, kOffset };
  Type type = Type::kOnset;
  double t = 0.0;
  int track = 0;
  double f0_hz = 0.0;
  double h_alpha_deg = 0.0;  ///< head frame: the track's mean (onset), its last 0.1 s (offset)
  std::optional<double> azimuth_world_deg;  ///< the same in the world frame, when yaw was fed
  bool broadband = false;                   ///< a sound without pitch (f0_hz 0)
};

/// The whole audition pipeline, streaming.
class Audition {
 public:
  explicit Audition(AuditionParameters params = {});
  ~Audition();
  Audition(Audition&&) noexcept;
  Audition& operator=(Audition&&) noexcept;

  /// Feeds a block (any length, contiguous with the previous one). `motors_active` says whether
  /// a motor ran during the block (JointState::anyMoving of the robot). Returns the frames
  /// completed by this block.
  /// `head_yaw_deg` (body yaw + neck pan, positive left), when given, puts each direction
  /// sample in the world frame as well (PitchTrack::world_direction_track).
  std::vector<AnalysisFrame> feed(const robot::AudioBlock& block, bool motors_active,
                                  std::optional<double> head_yaw_deg = std::nullopt);
  /// Ends the stream: open tracks get their offset.
  void finish();

  /// Events since the last call.
  std::vector<AudioEvent> takeEvents();
  /// All tracks so far (open ones included).
  [[nodiscard]] const std::vector<PitchTrack>& tracks() const;
  [[nodiscard]] const AuditionParameters& parameters() const;
  /// Improvement of the adaptive filter so far: external power before / after cancellation in
  /// the motor-dominated subbands (internal louder than external) while motors run, dB.
  [[nodiscard]] double cancellationDb() const;
  /// Samples fed so far that were NaN, infinite or beyond +-1: replaced by 0 (NaN, Inf) or
  /// limited to +-1 before any analysis, so that a glitch cannot stop the audition.
  [[nodiscard]] std::int64_t invalidSamples() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Interpolated peak of a periodic-Hann spectrum around local maximum bin k (Eq. 14 to 16 with
/// the corrections of docs/audition.md, plus the removal of the negative-frequency image).
/// Returns frequency in bins, amplitude (sinusoid amplitude) and phase at sample 0 of the frame.
struct InterpolatedPeak {
  double bin = 0.0;
  double amplitude = 0.0;
  double phase = 0.0;
};
InterpolatedPeak interpolatePeak(const std::vector<std::complex<float>>& spectrum, int k,
                                 int fft_size);

/// Periodic Hann window of length n.
std::vector<float> hannWindow(int n);

}  // namespace avsa::audio
