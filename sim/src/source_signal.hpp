#pragma once
// The signal a sound source emits (docs/acoustics.md, "Sources"): a harmonic tone (constant
// pitch or with vibrato), white or pink noise, a WAV file, an instrument or speech, gated on and
// off by its events with raised-cosine ramps, one sample at a time at 48 kHz. Private to
// avsa_sim (the propagator's sources).
#include <cstdint>
#include <utility>
#include <vector>

#include "avsa/sim/acoustics.hpp"
#include "dsp.hpp"

namespace avsa::sim {

/// A switch of a source's gate at a sample.
struct SourceEvent {
  std::int64_t sample;
  bool on;
};

struct SignalGenerator {
  /// The unit signal of `spec` scaled to its level (full_scale_db_spl: the level of 0 dBFS RMS),
  /// with its start and stop as the first events; `rng` seeds its noise.
  SignalGenerator(SoundSource spec, double full_scale_db_spl, dsp::Rng rng);
  /// The signal at sample n (called for n = 0, 1, 2, ... in order).
  double sample(std::int64_t n);
  /// When the source sounds, in emission time (seconds), clipped to [from_s, to_s): while its
  /// gate is on for a tone or noise; for a WAV, an instrument or speech, where its 5 ms windows
  /// reach 40 dB below its loudest (notes and phrases apart), as the gate plays them.
  [[nodiscard]] std::vector<std::pair<double, double>> activeSegments(double from_s,
                                                                      double to_s) const;

  SoundSource spec;
  double amplitude = 0.0;  // RMS target / RMS of the unit signal
  std::vector<double> partials;
  std::vector<float> wav;  // a WAV's, an instrument's or speech's samples
  bool wav_loop = true;
  std::size_t wav_pos = 0;
  double phase = 0.0;  // cycles of the fundamental
  // Constant-pitch tones: each partial's phasor e^{i 2 pi h phase} (re, im), advanced by its
  // step e^{i 2 pi h f0 / fs}, valid for sample osc_n and resynchronised from `phase` on the
  // control grid (independent of the block size).
  std::vector<double> osc_re, osc_im, step_re, step_im;
  std::int64_t osc_n = -1;
  std::vector<SourceEvent> events;
  std::size_t next_event = 0;
  bool gate = false;
  double env = 0.0;
  dsp::Rng rng;
  dsp::PinkFilter pink;

 private:
  double steadyToneSample(std::int64_t n, bool audible);
  /// Per 5 ms window of `wav`: whether it reaches 40 dB below the loudest window.
  std::vector<bool> wav_active_;
};

}  // namespace avsa::sim
