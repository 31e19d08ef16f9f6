#pragma once
// WAV files through libsndfile: reading any PCM or float WAV, writing the robot's four-channel
// 48 kHz float32 recordings atomically.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "avsa/common/atomic_file.hpp"
#include "avsa/robot/types.hpp"

namespace avsa::robot {

struct WavData {
  int sample_rate = 0;
  int channels = 0;
  std::vector<float> interleaved;  ///< frames x channels, in [-1, 1]

  [[nodiscard]] std::size_t frames() const {
    return channels > 0 ? interleaved.size() / static_cast<std::size_t>(channels) : 0;
  }
};

/// Reads a whole sound file. Throws avsa::Error naming the file and libsndfile's reason.
WavData readWav(const std::filesystem::path& path);

/// Reads a four-channel 48 kHz recording into an AudioBlock (channel order of
/// docs/architecture.md, "Frames, units, conventions"). Throws avsa::Error naming the file if it
/// has another channel count or rate.
AudioBlock readAudioWav(const std::filesystem::path& path);

/// A four-channel 48 kHz recording read block by block (memory independent of its length),
/// with the checks of readWav on every block read.
class AudioWavStream {
 public:
  explicit AudioWavStream(const std::filesystem::path& path);
  ~AudioWavStream();
  AudioWavStream(const AudioWavStream&) = delete;
  AudioWavStream& operator=(const AudioWavStream&) = delete;
  [[nodiscard]] std::int64_t frames() const { return frames_; }
  /// Frames [first, first + count) into `out`'s channels (out.first_sample is set to first).
  /// Throws avsa::Error when they are not in the file or hold non-finite samples.
  void read(std::int64_t first, std::int64_t count, AudioBlock& out);

 private:
  std::filesystem::path path_;
  void* file_ = nullptr;  ///< SNDFILE*
  std::int64_t frames_ = 0;
  std::vector<float> buffer_;
};

/// A four-channel 48 kHz float32 WAV written block by block into a staging file beside `path`
/// (memory independent of the recording's length); commit() finalises it and puts it in place.
/// Uncommitted (an error, a signal), the staging file goes with the writer and `path` stays as
/// it was. Throws avsa::Error naming `path`.
class AudioWavWriter {
 public:
  explicit AudioWavWriter(const std::filesystem::path& path);
  ~AudioWavWriter();
  AudioWavWriter(const AudioWavWriter&) = delete;
  AudioWavWriter& operator=(const AudioWavWriter&) = delete;
  void write(const AudioBlock& block);
  void commit();
  [[nodiscard]] std::int64_t frames() const { return frames_; }

 private:
  std::filesystem::path path_;
  std::unique_ptr<StagingFile> staging_;
  void* file_ = nullptr;  ///< SNDFILE*
  std::vector<float> interleaved_;
  std::int64_t frames_ = 0;
};

/// Writes the block's four channels as a 48 kHz float32 WAV, atomically.
void writeAudioWavAtomically(const std::filesystem::path& path, const AudioBlock& block);

}  // namespace avsa::robot
