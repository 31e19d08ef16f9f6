#include "avsa/robot/wav.hpp"

#include <sndfile.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string_view>

#include "avsa/common/atomic_file.hpp"
#include "avsa/common/error.hpp"

namespace avsa::robot {
namespace {

using SndFile = std::unique_ptr<SNDFILE, int (*)(SNDFILE*)>;

/// Float files can hold anything; the pipeline's filters must never see NaN, inf or values far
/// beyond full scale (1e3 is 60 dB above it). `first_frame` places the samples in the file.
void checkSamples(const std::filesystem::path& path, const std::vector<float>& interleaved,
                  int channels, int rate, std::int64_t first_frame) {
  std::size_t bad = 0;
  std::size_t first = 0;
  for (std::size_t i = 0; i < interleaved.size(); ++i) {
    if (!(std::abs(interleaved[i]) <= 1e3f)) {
      if (bad++ == 0) first = i;
    }
  }
  if (bad == 0) return;
  const auto ch = static_cast<std::size_t>(std::max(1, channels));
  char b[200];
  std::snprintf(
      b, sizeof(b),
      ": %zu samples are NaN, infinite or beyond 1000 x full scale (the first at "
      "%.4f s, channel %zu); expected finite samples",
      bad,
      static_cast<double>(first_frame + static_cast<std::int64_t>(first / ch)) / std::max(1, rate),
      first % ch);
  throw Error(path.string() + b);
}

/// A RIFF/WAVE file whose data chunk declares more bytes than the file holds was cut off
/// (a copy or a recorder that stopped): libsndfile would read the part that is there as if it
/// were the whole recording. Other containers (RF64, AIFF, ...) are left to libsndfile.
void checkNotTruncated(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (!in || ec) return;  // sf_open reports it
  const auto u32 = [](const unsigned char* b) {
    return std::uint32_t{b[0]} | std::uint32_t{b[1]} << 8 | std::uint32_t{b[2]} << 16 |
           std::uint32_t{b[3]} << 24;
  };
  std::array<unsigned char, 12> riff{};
  if (!in.read(reinterpret_cast<char*>(riff.data()), 12) ||
      std::string_view(reinterpret_cast<const char*>(riff.data()), 4) != "RIFF" ||
      std::string_view(reinterpret_cast<const char*>(riff.data()) + 8, 4) != "WAVE")
    return;
  std::uintmax_t pos = 12;
  std::uint32_t block_align = 0;
  for (int chunks = 0; chunks < 64 && pos + 8 <= size; ++chunks) {
    std::array<unsigned char, 8> h{};
    in.seekg(static_cast<std::streamoff>(pos));
    if (!in.read(reinterpret_cast<char*>(h.data()), 8)) return;
    const std::string_view id(reinterpret_cast<const char*>(h.data()), 4);
    const std::uint32_t len = u32(h.data() + 4);
    if (id == "fmt " && len >= 14) {
      std::array<unsigned char, 14> f{};
      if (!in.read(reinterpret_cast<char*>(f.data()), 14)) return;
      block_align = std::uint32_t{f[12]} | std::uint32_t{f[13]} << 8;
    } else if (id == "data") {
      // 0 and 0xFFFFFFFF are the placeholders of a writer that never finished its header.
      if (len == 0 || len == 0xFFFFFFFFu || pos + 8 + len <= size) return;
      const std::uintmax_t held = size - (pos + 8);
      char b[200];
      if (block_align > 0) {
        std::snprintf(b, sizeof(b),
                      ": truncated: the data chunk declares %ju frames, the file holds %ju; "
                      "expected a complete recording",
                      static_cast<std::uintmax_t>(len / block_align), held / block_align);
      } else {
        std::snprintf(b, sizeof(b),
                      ": truncated: the data chunk declares %u bytes, the file holds %ju; "
                      "expected a complete recording",
                      len, held);
      }
      throw Error(path.string() + b);
    }
    pos += 8 + std::uintmax_t{len} + (len & 1u);
  }
}

/// What every reader refuses in a header: 8-bit samples (a byte of resolution; not a
/// recording of this robot) and impossible frame or channel counts.
void checkHeader(const std::filesystem::path& path, const SF_INFO& info) {
  const int subtype = info.format & SF_FORMAT_SUBMASK;
  if (subtype == SF_FORMAT_PCM_U8 || subtype == SF_FORMAT_PCM_S8)
    throw Error(path.string() + ": 8-bit samples; expected 16-, 24- or 32-bit PCM or 32-bit float");
  if (info.frames < 0 || info.channels <= 0)
    throw Error(path.string() + ": a damaged header (frames or channels)");
}

/// A recording of the robot: four channels at 48 kHz.
void checkRecording(const std::filesystem::path& path, int channels, int rate) {
  if (channels != AudioBlock::kChannels) {
    throw Error(
        path.string() + ": " + std::to_string(channels) +
        " channels; expected 4 (external left, external right, internal left, internal right)");
  }
  if (rate != AudioBlock::kSampleRate) {
    throw Error(path.string() + ": sample rate " + std::to_string(rate) + " Hz; expected 48000 Hz");
  }
}

}  // namespace

WavData readWav(const std::filesystem::path& path) {
  checkNotTruncated(path);
  SF_INFO info{};
  SndFile f(sf_open(path.string().c_str(), SFM_READ, &info), sf_close);
  if (!f) throw Error(path.string() + ": cannot read the sound file: " + sf_strerror(nullptr));
  checkHeader(path, info);
  constexpr sf_count_t kMaxSamples = sf_count_t{1} << 31;  // 8 GiB of float: not a recording
  if (info.frames > kMaxSamples / info.channels)
    throw Error(path.string() + ": " + std::to_string(info.frames) +
                " frames; expected at most 2^31 samples in all");
  WavData out;
  out.sample_rate = info.samplerate;
  out.channels = info.channels;
  out.interleaved.resize(static_cast<std::size_t>(info.frames * info.channels));
  const sf_count_t got = sf_readf_float(f.get(), out.interleaved.data(), info.frames);
  out.interleaved.resize(static_cast<std::size_t>(got * info.channels));
  checkSamples(path, out.interleaved, out.channels, out.sample_rate, 0);
  return out;
}

AudioWavStream::AudioWavStream(const std::filesystem::path& path) : path_(path) {
  checkNotTruncated(path);
  SF_INFO info{};
  SNDFILE* f = sf_open(path.string().c_str(), SFM_READ, &info);
  if (f == nullptr)
    throw Error(path.string() + ": cannot read the sound file: " + sf_strerror(nullptr));
  file_ = f;
  try {
    checkHeader(path, info);
    checkRecording(path, info.channels, info.samplerate);
  } catch (const Error&) {
    sf_close(f);
    file_ = nullptr;
    throw;
  }
  frames_ = info.frames;
}

AudioWavStream::~AudioWavStream() {
  if (file_ != nullptr) sf_close(static_cast<SNDFILE*>(file_));
}

void AudioWavStream::read(std::int64_t first, std::int64_t count, AudioBlock& out) {
  if (first < 0 || count < 0 || first > frames_ || count > frames_ - first)
    throw Error(path_.string() + ": frames " + std::to_string(first) + " to " +
                std::to_string(first + count) + " are not in the file (" + std::to_string(frames_) +
                " frames)");
  auto* f = static_cast<SNDFILE*>(file_);
  if (sf_seek(f, first, SEEK_SET) != first)
    throw Error(path_.string() + ": cannot seek to frame " + std::to_string(first));
  constexpr auto kCh = static_cast<std::size_t>(AudioBlock::kChannels);
  buffer_.resize(static_cast<std::size_t>(count) * kCh);
  if (sf_readf_float(f, buffer_.data(), count) != count)
    throw Error(path_.string() + ": the file ends before frame " + std::to_string(first + count));
  checkSamples(path_, buffer_, AudioBlock::kChannels, AudioBlock::kSampleRate, first);
  out.first_sample = first;
  const auto n = static_cast<std::size_t>(count);
  for (std::size_t c = 0; c < kCh; ++c) {
    out.channels[c].resize(n);
    for (std::size_t i = 0; i < n; ++i) out.channels[c][i] = buffer_[kCh * i + c];
  }
}

AudioBlock readAudioWav(const std::filesystem::path& path) {
  const WavData wav = readWav(path);
  checkRecording(path, wav.channels, wav.sample_rate);
  AudioBlock block;
  const std::size_t n = wav.frames();
  for (std::size_t c = 0; c < 4; ++c) {
    block.channels[c].resize(n);
    for (std::size_t i = 0; i < n; ++i) block.channels[c][i] = wav.interleaved[4 * i + c];
  }
  return block;
}

AudioWavWriter::AudioWavWriter(const std::filesystem::path& path)
    : path_(path), staging_(std::make_unique<StagingFile>(path)) {
  SF_INFO info{};
  info.samplerate = AudioBlock::kSampleRate;
  info.channels = AudioBlock::kChannels;
  info.format = SF_FORMAT_WAV | SF_FORMAT_FLOAT;
  file_ = sf_open_fd(staging_->fd(), SFM_WRITE, &info, 0);  // the staging file keeps the fd
  if (file_ == nullptr) throw Error(path.string() + ": cannot write WAV: " + sf_strerror(nullptr));
}

AudioWavWriter::~AudioWavWriter() {
  if (file_ != nullptr) sf_close(static_cast<SNDFILE*>(file_));
}

void AudioWavWriter::write(const AudioBlock& block) {
  if (file_ == nullptr) throw Error(path_.string() + ": written after commit (a bug)");
  const std::size_t n = block.frames();
  interleaved_.resize(4 * n);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t c = 0; c < 4; ++c) interleaved_[4 * i + c] = block.channels[c][i];
  }
  auto* f = static_cast<SNDFILE*>(file_);
  if (sf_writef_float(f, interleaved_.data(), static_cast<sf_count_t>(n)) !=
      static_cast<sf_count_t>(n)) {
    throw Error(path_.string() + ": WAV write failed: " + sf_strerror(f));
  }
  frames_ += static_cast<std::int64_t>(n);
}

void AudioWavWriter::commit() {
  if (file_ == nullptr) throw Error(path_.string() + ": committed twice (a bug)");
  const int closed = sf_close(static_cast<SNDFILE*>(file_));  // finalises the header
  file_ = nullptr;
  if (closed != 0) throw Error(path_.string() + ": WAV write failed: " + sf_error_number(closed));
  staging_->publish();
}

void writeAudioWavAtomically(const std::filesystem::path& path, const AudioBlock& block) {
  AudioWavWriter w(path);
  w.write(block);
  w.commit();
}

}  // namespace avsa::robot
