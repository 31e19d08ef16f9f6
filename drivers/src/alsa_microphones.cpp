#include "avsa/drivers/alsa_microphones.hpp"

#include <alsa/asoundlib.h>

#include <chrono>
#include <cmath>

#include "avsa/common/error.hpp"
#include "clock.hpp"

namespace avsa::drivers {
namespace {
void checkChannelMap(const AlsaMicrophoneConfig& c) {
  for (int ch : c.channel_map) {
    if (ch < 0 || ch >= c.device_channels)
      throw Error("microphones " + c.pcm + ": channel_map: expected device channels 0.." +
                  std::to_string(c.device_channels - 1));
  }
}
}  // namespace

AlsaMicrophones::AlsaMicrophones(AlsaMicrophoneConfig config) : c_(std::move(config)) {
  checkChannelMap(c_);
  int e = 0;
  if (c_.config_text.empty()) {
    e = snd_pcm_open(&pcm_, c_.pcm.c_str(), SND_PCM_STREAM_CAPTURE, 0);
  } else {
    snd_config_update();
    snd_config_t* top = nullptr;
    snd_config_copy(&top, snd_config);
    snd_input_t* in = nullptr;
    snd_input_buffer_open(&in, c_.config_text.c_str(), static_cast<ssize_t>(c_.config_text.size()));
    e = snd_config_load(top, in);
    snd_input_close(in);
    if (e < 0) {
      snd_config_delete(top);
      throw Error("microphones: config_text: not ALSA configuration (" +
                  std::string(snd_strerror(e)) + ")");
    }
    e = snd_pcm_open_lconf(&pcm_, c_.pcm.c_str(), SND_PCM_STREAM_CAPTURE, 0, top);
    snd_config_delete(top);
  }
  if (e < 0) {
    pcm_ = nullptr;
    throw Error("microphones: ALSA PCM '" + c_.pcm + "': cannot open: " + snd_strerror(e));
  }
  configure();
}

AlsaMicrophones::AlsaMicrophones(AlsaMicrophoneConfig config, _snd_pcm* open_pcm)
    : c_(std::move(config)), pcm_(open_pcm) {
  if (pcm_ == nullptr) throw Error("microphones " + c_.pcm + ": no ALSA PCM handle");
  try {
    checkChannelMap(c_);
  } catch (...) {
    snd_pcm_close(pcm_);
    pcm_ = nullptr;
    throw;
  }
  configure();
}

void AlsaMicrophones::configure() {
  const int e =
      snd_pcm_set_params(pcm_,
                         c_.format == AlsaMicrophoneConfig::Format::kS16 ? SND_PCM_FORMAT_S16_LE
                                                                         : SND_PCM_FORMAT_S32_LE,
                         SND_PCM_ACCESS_RW_INTERLEAVED, static_cast<unsigned>(c_.device_channels),
                         robot::AudioBlock::kSampleRate, 0, static_cast<unsigned>(c_.latency_us));
  if (e < 0) {
    snd_pcm_close(pcm_);
    pcm_ = nullptr;
    throw Error("microphones: ALSA PCM '" + c_.pcm + "': cannot capture " +
                std::to_string(c_.device_channels) + " channels at 48 kHz: " + snd_strerror(e));
  }
  last_read_ = steadySeconds();
}

AlsaMicrophones::~AlsaMicrophones() {
  if (pcm_ != nullptr) snd_pcm_close(pcm_);
}

robot::AudioBlock AlsaMicrophones::read() {
  const bool s16 = c_.format == AlsaMicrophoneConfig::Format::kS16;
  const auto n = static_cast<std::size_t>(c_.period_frames);
  const auto ch = static_cast<std::size_t>(c_.device_channels);
  std::vector<std::int16_t> b16(s16 ? n * ch : 0);
  std::vector<std::int32_t> b32(s16 ? 0 : n * ch);
  snd_pcm_sframes_t got = 0;
  for (int attempt = 0; attempt < 3; ++attempt) {
    got = s16 ? snd_pcm_readi(pcm_, b16.data(), n) : snd_pcm_readi(pcm_, b32.data(), n);
    if (got >= 0) break;
    if (snd_pcm_recover(pcm_, static_cast<int>(got), 1) < 0)
      throw Error("microphones: ALSA PCM '" + c_.pcm + "': " + snd_strerror(static_cast<int>(got)));
    if (got == -EPIPE) {
      // Overrun: the device dropped what it held unread (the backlog after the last read) and
      // everything it captured since; it restarts with the retry below, so the clock says how
      // many samples are gone.
      const double now = steadySeconds();
      const auto lost =
          backlog_ + std::llround((now - last_read_) * robot::AudioBlock::kSampleRate);
      gaps_.emplace_back(next_sample_, lost);
      next_sample_ += lost;
    }
  }
  if (got < 0) throw Error("microphones: ALSA PCM '" + c_.pcm + "': capture keeps failing");
  last_read_ = steadySeconds();
  const snd_pcm_sframes_t unread = snd_pcm_avail(pcm_);
  backlog_ = unread > 0 ? unread : 0;
  robot::AudioBlock block;
  block.first_sample = next_sample_;
  const double full = s16 ? 32768.0 : 2147483648.0;
  for (int c = 0; c < robot::AudioBlock::kChannels; ++c) {
    auto& out = block.channels[static_cast<std::size_t>(c)];
    out.resize(static_cast<std::size_t>(got));
    const auto src = static_cast<std::size_t>(c_.channel_map[static_cast<std::size_t>(c)]);
    for (std::size_t k = 0; k < static_cast<std::size_t>(got); ++k) {
      const double v = s16 ? b16[k * ch + src] : b32[k * ch + src];
      out[k] = static_cast<float>(v / full);
      block.clipped = block.clipped || std::abs(v) >= full - 1;
    }
  }
  next_sample_ += got;
  return block;
}

}  // namespace avsa::drivers
