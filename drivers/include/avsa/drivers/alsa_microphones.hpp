#pragma once
// The four microphones through ALSA (libasound): 48 kHz capture, S16 or S32 converted to float,
// a configurable channel map, and xrun recovery that records the lost span instead of hiding it.
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "avsa/robot/types.hpp"

struct _snd_pcm;

namespace avsa::drivers {

struct AlsaMicrophoneConfig {
  std::string pcm = "default";  ///< ALSA PCM name, e.g. hw:1,0 or a name of `config_text`
  /// Extra ALSA configuration (e.g. a PCM that captures from a file, for tests), merged over
  /// the system's.
  std::string config_text;
  int device_channels = 4;
  /// Device channel of each robot channel: external left, external right, internal left,
  /// internal right (docs/architecture.md).
  std::array<int, robot::AudioBlock::kChannels> channel_map{0, 1, 2, 3};
  enum class Format { kS16, kS32 };
  Format format = Format::kS32;
  int period_frames = 480;  ///< 10 ms
  int latency_us = 100000;
};

class AlsaMicrophones {
 public:
  /// Opens and configures the PCM (exactly 48 kHz). Throws avsa::Error naming the PCM.
  explicit AlsaMicrophones(AlsaMicrophoneConfig config);
  /// Takes ownership of a capture PCM opened elsewhere (for example an application-defined
  /// `snd_pcm_ioplug` device) and configures it as above; `config.pcm` only names it in errors.
  AlsaMicrophones(AlsaMicrophoneConfig config, _snd_pcm* open_pcm);
  ~AlsaMicrophones();
  AlsaMicrophones(const AlsaMicrophones&) = delete;
  AlsaMicrophones& operator=(const AlsaMicrophones&) = delete;

  /// One period, blocking. After an overrun the lost span (the backlog left after the last read
  /// plus the steady-clock time until the restart) is recorded in gaps() and the sample clock
  /// jumps over it: first_sample stays true.
  robot::AudioBlock read();
  /// The sample clock: the index of the next sample read() returns.
  [[nodiscard]] std::int64_t nextSample() const { return next_sample_; }
  [[nodiscard]] int periodFrames() const { return c_.period_frames; }
  /// (first sample, length) of every span lost to an overrun.
  [[nodiscard]] const std::vector<std::pair<std::int64_t, std::int64_t>>& gaps() const {
    return gaps_;
  }

 private:
  void configure();

  AlsaMicrophoneConfig c_;
  _snd_pcm* pcm_ = nullptr;
  std::int64_t next_sample_ = 0;
  double last_read_ = 0.0;
  std::int64_t backlog_ = 0;  ///< frames captured but unread after the last read
  std::vector<std::pair<std::int64_t, std::int64_t>> gaps_;
};

}  // namespace avsa::drivers
