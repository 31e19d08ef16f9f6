#include "avsa/robot/wav.hpp"

#include <sndfile.h>
#include <unistd.h>

#include <memory>

#include "avsa/robot/error.hpp"

namespace avsa::robot {
namespace {

using SndFile = std::unique_ptr<SNDFILE, int (*)(SNDFILE*)>;

}  // namespace

WavData readWav(const std::filesystem::path& path) {
  SF_INFO info{};
  SndFile f(sf_open(path.string().c_str(), SFM_READ, &info), sf_close);
  if (!f) throw Error(path.string() + ": cannot read the sound file: " + sf_strerror(nullptr));
  WavData out;
  out.sample_rate = info.samplerate;
  out.channels = info.channels;
  out.interleaved.resize(static_cast<std::size_t>(info.frames * info.channels));
  const sf_count_t got = sf_readf_float(f.get(), out.interleaved.data(), info.frames);
  out.interleaved.resize(static_cast<std::size_t>(got * info.channels));
  return out;
}

AudioBlock readAudioWav(const std::filesystem::path& path) {
  const WavData wav = readWav(path);
  if (wav.channels != AudioBlock::kChannels) {
    throw Error(
        path.string() + ": " + std::to_string(wav.channels) +
        " channels; expected 4 (external left, external right, internal left, internal right)");
  }
  if (wav.sample_rate != AudioBlock::kSampleRate) {
    throw Error(path.string() + ": sample rate " + std::to_string(wav.sample_rate) +
                " Hz; expected 48000 Hz");
  }
  AudioBlock block;
  const std::size_t n = wav.frames();
  for (std::size_t c = 0; c < 4; ++c) {
    block.channels[c].resize(n);
    for (std::size_t i = 0; i < n; ++i) block.channels[c][i] = wav.interleaved[4 * i + c];
  }
  return block;
}

void writeAudioWavAtomically(const std::filesystem::path& path, const AudioBlock& block) {
  namespace fs = std::filesystem;
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::string name = path.filename().string();
  name.insert(0, 1, '.');
  name.append(".XXXXXX");
  std::string tmpl = (dir / name).string();
  const int fd = ::mkstemp(tmpl.data());
  if (fd < 0) throw Error(path.string() + ": cannot create a temporary file beside it");
  const fs::path tmp = tmpl;
  SF_INFO info{};
  info.samplerate = AudioBlock::kSampleRate;
  info.channels = AudioBlock::kChannels;
  info.format = SF_FORMAT_WAV | SF_FORMAT_FLOAT;
  {
    SndFile f(sf_open_fd(fd, SFM_WRITE, &info, SF_TRUE), sf_close);
    if (!f) {
      fs::remove(tmp);
      throw Error(path.string() + ": cannot write WAV: " + sf_strerror(nullptr));
    }
    const std::size_t n = block.frames();
    std::vector<float> interleaved(4 * n);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t c = 0; c < 4; ++c) interleaved[4 * i + c] = block.channels[c][i];
    }
    if (sf_writef_float(f.get(), interleaved.data(), static_cast<sf_count_t>(n)) !=
        static_cast<sf_count_t>(n)) {
      fs::remove(tmp);
      throw Error(path.string() + ": WAV write failed: " + sf_strerror(f.get()));
    }
    sf_write_sync(f.get());
  }
  fs::permissions(tmp, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                           fs::perms::others_read);
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp);
    throw Error(path.string() + ": cannot replace the file: " + ec.message());
  }
}

}  // namespace avsa::robot
