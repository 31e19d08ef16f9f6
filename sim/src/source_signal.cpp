#include "source_signal.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "avsa/common/error.hpp"
#include "avsa/robot/wav.hpp"

namespace avsa::sim {
namespace {

using robot::AudioBlock;

constexpr double kFs = AudioBlock::kSampleRate;
constexpr int kControl = 48;  // the propagator's control grid: tones resynchronise on it
constexpr std::size_t kActivityWindow = 240;  // 5 ms: activeSegments' resolution

std::vector<float> loadWav(const SoundSource& src, const WavSignal& wav) {
  const std::string where = src.label() + ": wav '" + wav.path.string() + "'";
  robot::WavData data;
  try {
    data = robot::readWav(wav.path);
  } catch (const Error& e) {
    throw Error(src.label() + ": wav: " + e.what());
  }
  if (data.sample_rate != AudioBlock::kSampleRate) {
    throw Error(where + ": sample rate " + std::to_string(data.sample_rate) +
                " Hz; expected 48000 Hz (resample it first, e.g. sox IN.wav -r 48000 OUT.wav)");
  }
  // Several channels are mixed down to one.
  std::vector<float> mono(data.frames());
  double energy = 0.0;
  for (std::size_t i = 0; i < mono.size(); ++i) {
    double sum = 0.0;
    for (int c = 0; c < data.channels; ++c)
      sum += data.interleaved[i * static_cast<std::size_t>(data.channels) +
                              static_cast<std::size_t>(c)];
    mono[i] = static_cast<float>(sum / data.channels);
    energy += static_cast<double>(mono[i]) * mono[i];
  }
  if (mono.empty() || energy == 0.0) throw Error(where + ": the file is empty or silent");
  return mono;
}

}  // namespace

SignalGenerator::SignalGenerator(SoundSource spec_in, double full_scale_db_spl, dsp::Rng rng_in)
    : spec(std::move(spec_in)), rng(rng_in) {
  double unit_rms = 1.0;
  if (const auto* tone = std::get_if<HarmonicTone>(&spec.signal)) {
    double power = 0.0;
    for (std::size_t h = 0; h < tone->harmonic_amplitudes.size(); ++h) {
      if ((h + 1) * tone->f0_hz * (1.0 + tone->vibrato_depth) >= 20000.0) break;
      partials.push_back(tone->harmonic_amplitudes[h]);
      power += 0.5 * tone->harmonic_amplitudes[h] * tone->harmonic_amplitudes[h];
    }
    unit_rms = std::sqrt(power);
    for (std::size_t h = 1; h <= partials.size(); ++h) {
      const double w = 2.0 * M_PI * static_cast<double>(h) * tone->f0_hz / kFs;
      step_re.push_back(std::cos(w));
      step_im.push_back(std::sin(w));
    }
    osc_re.assign(partials.size(), 0.0);
    osc_im.assign(partials.size(), 0.0);
  } else if (const auto* file = std::get_if<WavSignal>(&spec.signal)) {
    wav = loadWav(spec, *file);
    wav_loop = file->loop;
    double e = 0.0;
    for (float v : wav) e += static_cast<double>(v) * v;
    unit_rms = std::sqrt(e / static_cast<double>(wav.size()));
  } else if (const auto* inst = std::get_if<InstrumentSignal>(&spec.signal)) {
    RenderedSound r = renderInstrument(*inst, spec.label());
    wav = std::move(r.samples);
    wav_loop = inst->loop;
    unit_rms = r.active_rms;
  } else if (const auto* speech = std::get_if<SpeechSignal>(&spec.signal)) {
    RenderedSound r = renderSpeech(*speech, spec.label());
    wav = std::move(r.samples);
    wav_loop = speech->loop;
    unit_rms = r.active_rms;
  }
  amplitude = splToAmplitude(spec.level_db_spl, full_scale_db_spl) / unit_rms;
  if (!wav.empty()) {
    std::vector<double> power;
    for (std::size_t i = 0; i < wav.size(); i += kActivityWindow) {
      double e = 0.0;
      const std::size_t end = std::min(wav.size(), i + kActivityWindow);
      for (std::size_t k = i; k < end; ++k) e += static_cast<double>(wav[k]) * wav[k];
      power.push_back(e / static_cast<double>(end - i));
    }
    const double peak = *std::max_element(power.begin(), power.end());
    for (const double e : power) wav_active_.push_back(e >= peak * 1e-4);  // -40 dB
  }
  events.push_back({std::llround(spec.start_s * kFs), true});
  if (std::isfinite(spec.stop_s)) events.push_back({std::llround(spec.stop_s * kFs), false});
}

std::vector<std::pair<double, double>> SignalGenerator::activeSegments(double from_s,
                                                                       double to_s) const {
  std::vector<std::pair<double, double>> out;
  const auto add = [&](double a, double b) {
    a = std::max(a, from_s);
    b = std::min(b, to_s);
    if (b <= a) return;
    if (!out.empty() && std::abs(out.back().second - a) < 1e-12) {
      out.back().second = b;  // a window continuing the last
    } else {
      out.emplace_back(a, b);
    }
  };
  // The gate's on intervals, in samples, from the events in order.
  bool on = false;
  std::int64_t since = 0;
  std::vector<std::pair<std::int64_t, std::int64_t>> gates;
  for (const auto& e : events) {
    if (e.on && !on) since = e.sample;
    if (!e.on && on) gates.emplace_back(since, e.sample);
    on = e.on;
  }
  if (on) gates.emplace_back(since, std::numeric_limits<std::int64_t>::max() / 2);
  for (const auto& [a, b] : gates) {
    const double ta = static_cast<double>(a) / kFs;
    const double tb = static_cast<double>(b) / kFs;
    if (tb <= from_s || ta >= to_s) continue;
    if (wav.empty()) {
      add(ta, tb);
      continue;
    }
    // A WAV plays from its start at the gate's onset, looping or once.
    const auto windows = static_cast<std::int64_t>(wav_active_.size());
    const std::int64_t first = std::max<std::int64_t>(
        0, static_cast<std::int64_t>(std::floor((from_s - ta) * kFs / kActivityWindow)) - 1);
    for (std::int64_t w = first;; ++w) {
      const double wa = ta + static_cast<double>(w * kActivityWindow) / kFs;
      if (wa >= std::min(tb, to_s)) break;
      if (!wav_loop && w >= windows) break;
      if (wav_active_[static_cast<std::size_t>(w % windows)])
        add(wa, std::min(tb, wa + static_cast<double>(kActivityWindow) / kFs));
    }
  }
  return out;
}

double SignalGenerator::sample(std::int64_t n) {
  while (next_event < events.size() && events[next_event].sample <= n) {
    const bool on = events[next_event++].on;
    if (on && !gate) wav_pos = 0;  // a WAV plays from its start at each onset
    gate = on;
  }
  const double attack = std::max(spec.attack_s * kFs, 1.0);
  const double release = std::max(spec.release_s * kFs, 1.0);
  env = gate ? std::min(1.0, env + 1.0 / attack) : std::max(0.0, env - 1.0 / release);
  // Raised-cosine ramps; no cosine while the source is steadily on or off.
  const double gain = env >= 1.0 ? 1.0 : (env <= 0.0 ? 0.0 : 0.5 - 0.5 * std::cos(M_PI * env));
  double x = 0.0;
  if (const auto* tone = std::get_if<HarmonicTone>(&spec.signal)) {
    if (tone->vibrato_depth == 0.0) {
      x = steadyToneSample(n, gain > 0.0);
      phase += tone->f0_hz / kFs;
    } else {
      if (gain > 0.0) {
        const double w = 2.0 * M_PI * phase;
        const double s1 = std::sin(w);
        const double c2 = 2.0 * std::cos(w);
        double prev = 0.0;  // sin(0 w)
        double cur = s1;    // sin(1 w)
        for (double a : partials) {
          x += a * cur;
          const double nxt = c2 * cur - prev;
          prev = cur;
          cur = nxt;
        }
      }
      const double t = static_cast<double>(n) / kFs;
      phase += tone->f0_hz *
               (1.0 + tone->vibrato_depth * std::sin(2.0 * M_PI * tone->vibrato_rate_hz * t)) / kFs;
    }
    phase -= std::floor(phase);
  } else if (!wav.empty()) {  // a WAV, an instrument or speech
    if (gain > 0.0 && wav_pos < wav.size()) {
      x = wav[wav_pos++];
      if (wav_loop && wav_pos == wav.size()) wav_pos = 0;
    }
  } else if (gain > 0.0) {
    const auto& noise = std::get<NoiseSignal>(spec.signal);
    const double w = rng.gaussian();
    x = noise.color == NoiseSignal::Color::kPink ? pink(w) : w;
  }
  return amplitude * gain * x;
}

// sum_h a_h sin(2 pi h phase) of a constant-pitch tone by per-partial phasors: no sines per
// sample, and the partials are independent (vectorisable) where a Chebyshev recurrence is a
// serial chain.
double SignalGenerator::steadyToneSample(std::int64_t n, bool audible) {
  const std::size_t np = partials.size();
  if (osc_n != n || n % kControl == 0) {  // resynchronise from the exact phase
    const double w = 2.0 * M_PI * phase;
    const double c1 = std::cos(w);
    const double s1 = std::sin(w);
    double re = 1.0;
    double im = 0.0;
    for (std::size_t h = 0; h < np; ++h) {
      const double r = re * c1 - im * s1;
      im = re * s1 + im * c1;
      re = r;
      osc_re[h] = re;
      osc_im[h] = im;
    }
  }
  double acc[4] = {0.0, 0.0, 0.0, 0.0};
  if (audible) {
    for (std::size_t h = 0; h < np; ++h) acc[h % 4] += partials[h] * osc_im[h];
  }
  double* re = osc_re.data();
  double* im = osc_im.data();
  const double* sr = step_re.data();
  const double* si = step_im.data();
  for (std::size_t h = 0; h < np; ++h) {
    const double r = re[h] * sr[h] - im[h] * si[h];
    im[h] = re[h] * si[h] + im[h] * sr[h];
    re[h] = r;
  }
  osc_n = n + 1;
  return (acc[0] + acc[2]) + (acc[1] + acc[3]);
}

}  // namespace avsa::sim
