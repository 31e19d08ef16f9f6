#pragma once
// Sounds without pitch (noise, a clap, a fan switched on): activity against a learned
// background per subband, and direction by steered response power with the phase transform
// (SRP-PHAT) on the external pair, with the same interaural delay model as the harmonic
// directions (docs/audition.md, "Broadband sounds").
#include <array>
#include <complex>
#include <functional>
#include <optional>
#include <span>
#include <utility>
#include <vector>

namespace avsa::audio {

class BroadbandDetector {
 public:
  struct Config {
    int fft_size = 1024;
    double sample_rate = 48000.0;
    double hop_s = 0.0075;
    double min_hz = 300.0;
    double max_hz = 6000.0;
    double active_db = 10.0;       ///< a subband is active this far above its background
    double learn_s = 0.3;          ///< the first frames are the background (no detection)
    double floor_rise_db_s = 1.0;  ///< the background follows a lasting sound up this fast
    /// Time constants (s) of the background's level in dB where no sound is active: up, and
    /// down (faster, so that the end of a sound is soon background again).
    double floor_follow_s = 0.5;
    double floor_fall_s = 0.15;
    double active_fraction = 0.3;  ///< share of the usable subbands that must be active
    /// SRP-PHAT's peak over the bins used (1: one plane wave; a diffuse field, a room's
    /// reverberant tail, gives much less): below it the frame has no direction, no sound.
    double min_coherence = 0.3;
  };
  /// itd(f_hz, h_deg): interaural delay tau_L - tau_R (s) of azimuth h (positive right).
  using ItdModel = std::function<double(double, double)>;

  BroadbandDetector(Config config, const ItdModel& itd);

  struct Result {
    bool active = false;
    std::optional<double> h_deg;  ///< when active: the SRP-PHAT direction, -90..90 degrees
    /// Half the active subbands (2 at least) rose 3 dB over 2 and 3 frames before: a sound
    /// may begin here (a decay, a room's reverberation, only falls).
    bool rising = false;
  };

  /// One frame: the external pair's spectra after noise cancellation, their power and the
  /// internal pair's per bin, and bins to leave out (harmonic peaks, burst subbands). A bin
  /// is used only where the external pair is louder than the internal one (an outside sound;
  /// the robot's own motors and stoppers are louder inside the cover).
  Result analyse(std::span<const std::complex<float>> left,
                 std::span<const std::complex<float>> right, std::span<const double> p_ext,
                 std::span<const double> p_int, const std::vector<bool>& exclude);

 private:
  static constexpr int kSubbandBins = 8;
  static constexpr int kAzimuths = 181;  // -90..90 degrees, 1 degree

  /// The SRP-PHAT direction and its coherence (none with fewer than 8 bins).
  std::optional<std::pair<double, double>> direction(std::span<const std::complex<float>> left,
                                                     std::span<const std::complex<float>> right,
                                                     const std::vector<bool>& use) const;

  Config cfg_;
  int k_lo_ = 0;
  int k_hi_ = 0;                             // exclusive
  std::vector<std::complex<float>> steer_;   // [a * (k_hi - k_lo) + k - k_lo]: e^{-i w ITD}
  std::vector<double> floor_;                // per subband: background power per bin
  std::vector<std::array<double, 3>> past_;  // per subband: its power 1, 2, 3 frames ago
  std::vector<double> learn_sum_;
  std::vector<int> learn_count_;
  int frames_ = 0;
  int learn_frames_ = 0;
  double rise_ = 1.0;         // per frame
  double follow_rate_ = 0.0;  // per frame, of the log level
  double fall_rate_ = 0.0;
  std::vector<bool> use_;
};

}  // namespace avsa::audio
