#include "avsa/drivers/alsa_microphones.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdint>
#include <filesystem>
#include <fstream>

#include "avsa/robot/error.hpp"

namespace avsa::drivers {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

/// A raw S32 4-channel capture file: sample n of device channel c is (4 n + c) 1000.
fs::path rawInput() {
  const fs::path p =
      fs::temp_directory_path() / ("avsa_alsa_" + std::to_string(::getpid()) + ".raw");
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

}  // namespace
}  // namespace avsa::drivers
