#include "avsa/robot/wav.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sndfile.h>

#include <filesystem>

#include "avsa/common/error.hpp"

namespace avsa::robot {
namespace {

namespace fs = std::filesystem;

std::string writeRaw(const std::string& name, int channels, int rate) {
  const auto path = (fs::temp_directory_path() / name).string();
  SF_INFO info{};
  info.samplerate = rate;
  info.channels = channels;
  info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
  std::vector<short> data(static_cast<std::size_t>(100 * channels), 1000);
  sf_writef_short(f, data.data(), 100);
  sf_close(f);
  return path;
}

TEST(Wav, FourChannelRecordingsRoundTripExactly) {
  AudioBlock b;
  for (std::size_t c = 0; c < 4; ++c) {
    b.channels[c].resize(1000);
    for (std::size_t i = 0; i < 1000; ++i)
      b.channels[c][i] = static_cast<float>(0.001 * static_cast<double>(i) * (c + 1) - 0.5);
  }
  const fs::path p = fs::temp_directory_path() / "avsa_roundtrip.wav";
  writeAudioWavAtomically(p, b);
  const AudioBlock r = readAudioWav(p);
  EXPECT_EQ(r.channels, b.channels);
  fs::remove(p);
}

TEST(Wav, OtherChannelCountsAndRatesAreRefusedByName) {
  const auto stereo = writeRaw("avsa_stereo.wav", 2, 48000);
  EXPECT_THAT([&] { (void)readAudioWav(stereo); },
              ::testing::ThrowsMessage<Error>(::testing::AllOf(
                  ::testing::HasSubstr(stereo), ::testing::HasSubstr("2 channels; expected 4"))));
  const auto cd = writeRaw("avsa_44k.wav", 4, 44100);
  EXPECT_THAT([&] { (void)readAudioWav(cd); }, ::testing::ThrowsMessage<Error>(::testing::HasSubstr(
                                                   "sample rate 44100 Hz; expected 48000 Hz")));
  EXPECT_THAT([] { (void)readWav("/nonexistent/x.wav"); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("/nonexistent/x.wav")));
}

}  // namespace
}  // namespace avsa::robot
