#include "avsa/audio/audition.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "avsa/common/error.hpp"
#include "broadband.hpp"
#include "direction_model.hpp"
#include "noise_cancellation.hpp"
#include "peaks.hpp"
#include "pitch_grouping.hpp"
#include "stft.hpp"
#include "tracking.hpp"

namespace avsa::audio {
namespace {

using robot::AudioBlock;
constexpr double kFs = AudioBlock::kSampleRate;

}  // namespace

void AuditionParameters::validate() const {
  const auto fail = [](const std::string& f, const std::string& e) {
    throw Error("audition parameters: " + f + ": expected " + e);
  };
  if (fft_size < 64 || (fft_size & (fft_size - 1)) != 0) fail("fft_size", "a power of two >= 64");
  if (hop < 1 || hop > fft_size) fail("hop", "1..fft_size samples");
  if (!(speed_of_sound > 0.0)) fail("speed_of_sound", "> 0 m/s");
  if (!(mic_spacing > 0.0 && mic_spacing < 2.0)) fail("mic_spacing", "0 < b < 2 m");
  if (!(head_radius > 0.0)) fail("head_radius", "> 0 m");
  if (!(min_f0_hz > 0.0 && max_f0_hz > min_f0_hz)) fail("min_f0_hz/max_f0_hz", "0 < min < max");
  if (!(harmonic_tolerance > 0.0 && harmonic_tolerance < 0.2)) fail("harmonic_tolerance", "0..0.2");
  if (!(track_gap_s > 0.0 && track_hold_s >= track_gap_s && track_hold_s <= 10.0))
    fail("track_gap_s/track_hold_s", "0 < gap <= hold <= 10 s");
  if (broadband) {
    if (!(broadband_min_hz >= 50.0 && broadband_max_hz > broadband_min_hz + 500.0 &&
          broadband_max_hz <= max_harmonic_hz))
      fail("broadband_min_hz/broadband_max_hz",
           "50 Hz <= min, min + 500 Hz < max <= max_harmonic_hz");
    if (!(broadband_active_db >= 3.0 && broadband_active_db <= 60.0))
      fail("broadband_active_db", "3..60 dB");
    if (!(broadband_learn_s >= 0.0 && broadband_learn_s <= 10.0))
      fail("broadband_learn_s", "0..10 s");
    if (!(broadband_gap_s > 0.0 && broadband_gap_s <= 1.0))
      fail("broadband_gap_s", "0 < gap <= 1 s");
  }
}

struct Audition::Impl {
  explicit Impl(AuditionParameters p)
      : params((p.validate(), p)),
        window(hannWindow(p.fft_size)),
        stft(window),
        directions(params),
        canceller(params, window),
        grouper(params, directions),
        sounds(params, directions) {
    const int n = params.fft_size;
    bins = stft.bins();
    if (params.broadband) {
      BroadbandDetector::Config bc;
      bc.fft_size = n;
      bc.sample_rate = kFs;
      bc.hop_s = params.hop / kFs;
      bc.min_hz = params.broadband_min_hz;
      bc.max_hz = params.broadband_max_hz;
      bc.active_db = params.broadband_active_db;
      bc.learn_s = params.broadband_learn_s;
      broadband.emplace(bc, [this](double f, double h) { return directions.itd(f, h); });
    }
  }

  AnalysisFrame analyse(std::size_t start, double t_centre, bool motors) {
    // Per-frame buffers are the object's: allocating them every 7.5 ms cost more than using
    // them.
    auto& s = spectra;
    for (std::size_t c = 0; c < 4; ++c) stft.spectrum(buffer[c].data() + start, s[c]);
    AnalysisFrame frame;
    frame.t = t_centre;
    frame.motors_active = motors;
    const int nb = bins;
    // Sect. 7.1: the burst heuristic and the adaptive filter (noise_cancellation.cpp).
    std::vector<bool>& ignore = frame.ignored;
    frame.burst_subbands = canceller.process(s, motors, ignore, p_int, p_ext);
    // Peaks of the external pair above the spectral floor (spectral subtraction).
    std::vector<double>& p = p_ext;  // now after cancellation
    for (int k = 0; k < nb; ++k)
      p[static_cast<std::size_t>(k)] = std::norm(s[0][static_cast<std::size_t>(k)]) +
                                       std::norm(s[1][static_cast<std::size_t>(k)]);
    frame.peaks =
        extractPeaks(s[0], s[1], p, ignore, params, params.spectrum ? &frame.power_db : nullptr);
    // Sect. 7.2 and 7.3: pitches and their directions (pitch_grouping.cpp).
    frame.pitches = grouper.group(frame.peaks, motors, sounds, shares_upper);
    if (broadband) {
      // Sounds without pitch, on the bins no pitch holds (its harmonics' main lobes, +-3 bins)
      // and the burst heuristic left.
      // A harmonic's bins stay left out for kHarmonicHoldS after it was last seen: a room's
      // reverberation holds a sound's harmonics after its offset.
      std::vector<bool>& exclude = broadband_exclude;
      exclude.assign(ignore.begin(), ignore.end());
      harmonic_until.resize(static_cast<std::size_t>(nb), -1.0);
      for (const auto& fp : frame.pitches) {
        for (const auto& pk : fp.harmonics) {
          for (int k = std::max(0, pk.bin - 3); k <= std::min(nb - 1, pk.bin + 3); ++k)
            harmonic_until[static_cast<std::size_t>(k)] = t_centre + kHarmonicHoldS;
        }
      }
      for (int k = 0; k < nb; ++k) {
        if (harmonic_until[static_cast<std::size_t>(k)] >= t_centre)
          exclude[static_cast<std::size_t>(k)] = true;
      }
      const auto r = broadband->analyse(s[0], s[1], p, p_int, exclude);
      frame.broadband_active = r.active;
      frame.broadband_rising = r.rising;
      frame.broadband_h_deg = r.h_deg;
    }
    return frame;
  }

  std::vector<AnalysisFrame> feed(const AudioBlock& block, bool motors,
                                  std::optional<double> head_yaw_deg) {
    if (block.first_sample != buffer_start + static_cast<std::int64_t>(buffer[0].size())) {
      if (buffer_start == 0 && buffer[0].empty()) {
        buffer_start = block.first_sample;
        next_frame = block.first_sample;
      } else {
        throw Error("audition: audio block starts at sample " + std::to_string(block.first_sample) +
                    "; expected " +
                    std::to_string(buffer_start + static_cast<std::int64_t>(buffer[0].size())) +
                    " (blocks must be contiguous)");
      }
    }
    for (std::size_t c = 0; c < 4; ++c) {
      const std::size_t at = buffer[c].size();
      buffer[c].insert(buffer[c].end(), block.channels[c].begin(), block.channels[c].end());
      // Samples outside the contract (NaN, Inf, beyond +-1: a glitching device) would poison
      // the adaptive filter's weights and every spectrum after them: NaN and Inf become 0,
      // the rest is limited to +-1, and they are counted.
      for (std::size_t i = at; i < buffer[c].size(); ++i) {
        float& x = buffer[c][i];
        if (std::isfinite(x) && std::abs(x) <= 1.0f) continue;
        x = std::isfinite(x) ? std::clamp(x, -1.0f, 1.0f) : 0.0f;
        ++invalid_samples;
      }
    }
    std::vector<AnalysisFrame> frames;
    const auto n = static_cast<std::int64_t>(params.fft_size);
    while (next_frame + n <= buffer_start + static_cast<std::int64_t>(buffer[0].size())) {
      const auto start = static_cast<std::size_t>(next_frame - buffer_start);
      const double t = (static_cast<double>(next_frame) + 0.5 * params.fft_size) / kFs;
      frames.push_back(analyse(start, t, motors));
      frames.back().head_yaw_deg = head_yaw_deg;
      sounds.track(frames.back(), shares_upper);
      if (broadband) sounds.trackBroadband(frames.back());
      next_frame += params.hop;
    }
    // Drop samples no future frame needs.
    const auto drop =
        static_cast<std::size_t>(std::max<std::int64_t>(0, next_frame - buffer_start));
    if (drop > 0) {
      for (auto& b : buffer)
        b.erase(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(std::min(drop, b.size())));
      buffer_start += static_cast<std::int64_t>(drop);
    }
    return frames;
  }

  void finish() { sounds.finish(); }

  AuditionParameters params;
  std::vector<float> window;
  int bins = 0;
  Stft stft;
  std::array<std::vector<std::complex<float>>, 4> spectra;  ///< the frame's, per channel
  std::vector<double> p_int;                                ///< internal pair's power per bin
  std::vector<double> p_ext;                                ///< external pair's power per bin
  DirectionModel directions;
  MotorNoiseCanceller canceller;
  std::array<std::vector<float>, 4> buffer;
  std::int64_t buffer_start = 0;
  std::int64_t next_frame = 0;
  std::int64_t invalid_samples = 0;  ///< NaN, Inf or beyond +-1, replaced (feed)
  HarmonicGrouper grouper;
  SoundTracker sounds;
  std::vector<bool> shares_upper;  ///< per pitch of the frame just analysed: has an upper octave
  std::optional<BroadbandDetector> broadband;
  std::vector<bool> broadband_exclude;
  std::vector<double> harmonic_until;  ///< per bin: a harmonic was there until this time + hold
  static constexpr double kHarmonicHoldS = 0.5;
};

Audition::Audition(AuditionParameters params) : impl_(std::make_unique<Impl>(params)) {}
Audition::~Audition() = default;
Audition::Audition(Audition&&) noexcept = default;
Audition& Audition::operator=(Audition&&) noexcept = default;

std::vector<AnalysisFrame> Audition::feed(const robot::AudioBlock& block, bool motors_active,
                                          std::optional<double> head_yaw_deg) {
  return impl_->feed(block, motors_active, head_yaw_deg);
}
void Audition::finish() {
  impl_->finish();
}
std::vector<AudioEvent> Audition::takeEvents() {
  return impl_->sounds.takeEvents();
}
const std::vector<PitchTrack>& Audition::tracks() const {
  return impl_->sounds.tracks();
}
const AuditionParameters& Audition::parameters() const {
  return impl_->params;
}
std::int64_t Audition::invalidSamples() const {
  return impl_->invalid_samples;
}
double Audition::cancellationDb() const {
  return impl_->canceller.cancellationDb();
}

}  // namespace avsa::audio
