#include "avsa/drivers/alsa_microphones.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <alsa/asoundlib.h>
#include <alsa/pcm_external.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <thread>

#include "../support/temp_dir.hpp"
#include "avsa/common/error.hpp"

namespace avsa::drivers {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

/// A raw S32 4-channel capture file: sample n of device channel c is (4 n + c) 1000.
fs::path rawInput() {
  const fs::path p = avsa::test::processTempDir("avsa_alsa") / "capture.raw";
  std::ofstream f(p, std::ios::binary);
  for (std::int32_t n = 0; n < 4800; ++n) {
    for (std::int32_t c = 0; c < 4; ++c) {
      const std::int32_t v = (4 * n + c) * 1000;
      f.write(reinterpret_cast<const char*>(&v), sizeof(v));
    }
  }
  return p;
}

/// An ALSA PCM that captures from a file (the `file` plugin's infile over a `null` slave).
std::string fileCapture(const fs::path& raw) {
  return "pcm.avsa_test { type file slave.pcm { type null } file \"/dev/null\" infile \"" +
         raw.string() + "\" format \"raw\" }";
}

TEST(AlsaMicrophones, CapturesFourChannelsAt48kHzMapsChannelsAndConvertsToFloat) {
  AlsaMicrophoneConfig c;
  c.pcm = "avsa_test";
  c.config_text = fileCapture(rawInput());
  c.channel_map = {1, 0, 3, 2};  // the device's left and right are swapped
  AlsaMicrophones mics(c);
  std::int64_t expected_first = 0;
  for (int block = 0; block < 5; ++block) {
    const auto b = mics.read();
    ASSERT_EQ(b.frames(), 480u);
    EXPECT_EQ(b.first_sample, expected_first);  // contiguous on the sample clock
    for (std::size_t k = 0; k < b.frames(); k += 97) {
      const auto n = static_cast<double>(b.first_sample) + static_cast<double>(k);
      for (int ch = 0; ch < 4; ++ch) {
        const int device = c.channel_map[static_cast<std::size_t>(ch)];
        EXPECT_FLOAT_EQ(b.channels[static_cast<std::size_t>(ch)][k],
                        static_cast<float>((4 * n + device) * 1000 / 2147483648.0));
      }
    }
    expected_first += 480;
  }
  EXPECT_TRUE(mics.gaps().empty());
}

TEST(AlsaMicrophones, AMissingDeviceOrABadChannelMapIsAClearError) {
  AlsaMicrophoneConfig c;
  c.pcm = "avsa_no_such_pcm";
  EXPECT_THAT(
      [&] { AlsaMicrophones m(c); },
      ::testing::ThrowsMessage<Error>(HasSubstr("ALSA PCM 'avsa_no_such_pcm': cannot open")));
  c.channel_map = {0, 1, 2, 7};
  EXPECT_THAT(
      [&] { AlsaMicrophones m(c); },
      ::testing::ThrowsMessage<Error>(HasSubstr("channel_map: expected device channels 0..3")));
}

/// A capture device in the application (`snd_pcm_ioplug`) that runs on the steady clock like a
/// sound card: it captures 48 kHz in real time into a ring of `buffer_size` frames and overruns
/// when the reader falls behind by more than that. Sample n of device channel c (n counted from
/// the device's creation, across restarts) is (4 n + c) 1000, so a block says which device
/// samples it holds.
class RealTimeCaptureDevice {
 public:
  RealTimeCaptureDevice() : created_(now()) {
    callbacks_.start = [](snd_pcm_ioplug_t* io) {
      auto* d = self(io);
      d->started_ = now();
      ++d->starts_;
      return 0;
    };
    callbacks_.stop = [](snd_pcm_ioplug_t*) { return 0; };
    callbacks_.pointer = [](snd_pcm_ioplug_t* io) -> snd_pcm_sframes_t {
      const auto captured = self(io)->capturedSinceStart();
      if (captured - static_cast<std::int64_t>(io->appl_ptr) >
          static_cast<std::int64_t>(io->buffer_size))
        return -EPIPE;                                  // the ring overflowed
      return static_cast<snd_pcm_sframes_t>(captured);  // BOUNDARY_WA: the running count
    };
    callbacks_.transfer = [](snd_pcm_ioplug_t* io, const snd_pcm_channel_area_t* areas,
                             snd_pcm_uframes_t offset,
                             snd_pcm_uframes_t size) -> snd_pcm_sframes_t {
      const auto* d = self(io);
      const std::int64_t first = d->frameAt(d->started_) + static_cast<std::int64_t>(io->appl_ptr);
      for (snd_pcm_uframes_t k = 0; k < size; ++k) {
        for (unsigned c = 0; c < io->channels; ++c) {
          const auto bit = areas[c].first + areas[c].step * (offset + k);
          auto* sample =
              reinterpret_cast<std::int32_t*>(static_cast<char*>(areas[c].addr) + bit / 8);
          *sample =
              static_cast<std::int32_t>((4 * (first + static_cast<std::int64_t>(k)) + c) * 1000);
        }
      }
      return static_cast<snd_pcm_sframes_t>(size);
    };
    poll_fd_ = ::eventfd(1, EFD_NONBLOCK);  // always readable: readi waits by polling the clock
    io_.version = SND_PCM_IOPLUG_VERSION;
    io_.name = "avsa real-time capture test device";
    io_.flags = SND_PCM_IOPLUG_FLAG_BOUNDARY_WA;
    io_.poll_fd = poll_fd_;
    io_.poll_events = POLLIN;
    io_.callback = &callbacks_;
    io_.private_data = this;
    if (snd_pcm_ioplug_create(&io_, "avsa_realtime", SND_PCM_STREAM_CAPTURE, 0) < 0)
      throw std::runtime_error("snd_pcm_ioplug_create failed");
    const unsigned access[] = {SND_PCM_ACCESS_RW_INTERLEAVED};
    const unsigned format[] = {SND_PCM_FORMAT_S32_LE};
    snd_pcm_ioplug_set_param_list(&io_, SND_PCM_IOPLUG_HW_ACCESS, 1, access);
    snd_pcm_ioplug_set_param_list(&io_, SND_PCM_IOPLUG_HW_FORMAT, 1, format);
    snd_pcm_ioplug_set_param_minmax(&io_, SND_PCM_IOPLUG_HW_CHANNELS, 4, 4);
    snd_pcm_ioplug_set_param_minmax(&io_, SND_PCM_IOPLUG_HW_RATE, 48000, 48000);
    snd_pcm_ioplug_set_param_minmax(&io_, SND_PCM_IOPLUG_HW_PERIOD_BYTES, 16 * 64, 16 * 4800);
    snd_pcm_ioplug_set_param_minmax(&io_, SND_PCM_IOPLUG_HW_BUFFER_BYTES, 16 * 960, 16 * 9600);
  }
  ~RealTimeCaptureDevice() { ::close(poll_fd_); }
  RealTimeCaptureDevice(const RealTimeCaptureDevice&) = delete;
  RealTimeCaptureDevice& operator=(const RealTimeCaptureDevice&) = delete;

  /// The PCM; AlsaMicrophones takes it over and closes it (this object must outlive that).
  [[nodiscard]] snd_pcm_t* pcm() const { return io_.pcm; }
  [[nodiscard]] int starts() const { return starts_; }
  /// Decodes the device sample index from a float sample of device channel c.
  static std::int64_t sampleIndex(float v, int c) {
    return std::llround((static_cast<double>(v) * 2147483648.0 / 1000.0 - c) / 4.0);
  }

 private:
  static double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
  static RealTimeCaptureDevice* self(snd_pcm_ioplug_t* io) {
    return static_cast<RealTimeCaptureDevice*>(io->private_data);
  }
  [[nodiscard]] std::int64_t frameAt(double t) const {
    return static_cast<std::int64_t>(std::floor((t - created_) * 48000.0));
  }
  [[nodiscard]] std::int64_t capturedSinceStart() const {
    return frameAt(now()) - frameAt(started_);
  }

  snd_pcm_ioplug_callback_t callbacks_{};
  snd_pcm_ioplug_t io_{};
  int poll_fd_ = -1;
  double created_;
  double started_ = 0.0;
  int starts_ = 0;
};

TEST(AlsaMicrophones, AnOverrunIsRecoveredAndItsLostSpanRecordedOnTheSampleClock) {
  RealTimeCaptureDevice device;
  AlsaMicrophoneConfig c;
  c.pcm = "avsa_realtime";
  c.latency_us = 100000;  // a 100 ms ring: a reader 250 ms late overruns it
  AlsaMicrophones mics(c, device.pcm());
  std::vector<robot::AudioBlock> blocks;
  for (int k = 0; k < 3; ++k) blocks.push_back(mics.read());
  std::this_thread::sleep_for(std::chrono::milliseconds(250));  // the loop stalls
  for (int k = 0; k < 3; ++k) blocks.push_back(mics.read());

  ASSERT_EQ(device.starts(), 2);  // started, overran, recovered and restarted once
  ASSERT_EQ(mics.gaps().size(), 1u);
  EXPECT_EQ(mics.gaps()[0].first, 3 * 480);
  // Before the gap the sample clock is the device's; after it, the clock jumped by the recorded
  // span, which must be the device's true loss within a tenth of a period.
  const auto device_first = [](const robot::AudioBlock& b) {
    return RealTimeCaptureDevice::sampleIndex(b.channels[0][0], 0);
  };
  const std::int64_t origin = device_first(blocks[0]);
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    ASSERT_EQ(blocks[k].frames(), 480u);
    const std::int64_t truth = device_first(blocks[k]) - origin;
    if (k < 3) {
      EXPECT_EQ(blocks[k].first_sample, truth);
    } else {
      EXPECT_NEAR(static_cast<double>(blocks[k].first_sample), static_cast<double>(truth), 48.0)
          << "block " << k;
    }
    // Within a block the samples are contiguous: nothing is lost outside a recorded gap.
    const auto& ch = blocks[k].channels[0];
    EXPECT_EQ(RealTimeCaptureDevice::sampleIndex(ch.back(), 0) - device_first(blocks[k]), 479);
  }
  const double lost_ms = static_cast<double>(mics.gaps()[0].second) / 48.0;
  std::printf("overrun: lost %.1f ms, recorded first sample after the gap %lld vs device %lld\n",
              lost_ms, static_cast<long long>(blocks[3].first_sample),
              static_cast<long long>(device_first(blocks[3]) - origin));
  EXPECT_GT(lost_ms, 150.0);  // at least the stall beyond the ring
}

}  // namespace
}  // namespace avsa::drivers
