// The playing time of a standard MIDI file (SMF 1.0: the MThd header, MTrk chunks of delta-timed
// events, tempo meta events FF 51), read before FluidSynth renders it (docs/acoustics.md).
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "avsa/common/error.hpp"
#include "avsa/sim/acoustics.hpp"

namespace avsa::sim {
namespace {

constexpr std::uintmax_t kMaxMidiFileBytes = 16u << 20;

/// Reads big-endian integers and variable-length quantities from a byte range; any read past
/// its end is an error naming the file.
class Bytes {
 public:
  Bytes(const std::vector<unsigned char>& data, std::size_t from, std::size_t to,
        const std::string& where)
      : data_(data), at_(from), end_(to), where_(where) {}
  [[nodiscard]] bool done() const { return at_ >= end_; }
  [[nodiscard]] std::size_t at() const { return at_; }
  std::uint32_t byte() {
    if (at_ >= end_) fail("a track that ends where its length says");
    return data_[at_++];
  }
  std::uint32_t big(int bytes) {
    std::uint32_t v = 0;
    for (int i = 0; i < bytes; ++i) v = (v << 8) | byte();
    return v;
  }
  /// At most four bytes (a 28-bit value), as the format allows.
  std::uint32_t varLength() {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) {
      const std::uint32_t b = byte();
      v = (v << 7) | (b & 0x7f);
      if ((b & 0x80) == 0) return v;
    }
    fail("variable-length numbers of at most four bytes");
  }
  void skip(std::uint32_t n) {
    if (n > end_ - at_) fail("a track that ends where its length says");
    at_ += n;
  }
  [[noreturn]] void fail(const std::string& expected) const {
    throw Error(where_ + ": expected a standard MIDI file: " + expected + " (byte " +
                std::to_string(at_) + ")");
  }

 private:
  const std::vector<unsigned char>& data_;
  std::size_t at_;
  std::size_t end_;
  const std::string& where_;
};

struct Track {
  std::uint64_t end_tick = 0;
  std::map<std::uint64_t, std::uint32_t> tempi;  ///< tick -> microseconds per quarter note
};

Track readTrack(Bytes in) {
  Track t;
  std::uint32_t running = 0;  // running status: channel messages only
  while (!in.done()) {
    t.end_tick += in.varLength();
    std::uint32_t status = in.byte();
    if (status < 0x80) {
      if (running == 0) in.fail("a status byte before the first data byte");
      status = running;
      // the byte read is the first data byte: the message has one more, or none
      const std::uint32_t kind = status & 0xf0;
      if (kind != 0xc0 && kind != 0xd0) (void)in.byte();
      continue;
    }
    if (status == 0xff) {
      const std::uint32_t type = in.byte();
      const std::uint32_t length = in.varLength();
      if (type == 0x51 && length == 3) {
        t.tempi[t.end_tick] = in.big(3);
      } else {
        in.skip(length);
      }
      running = 0;
      if (type == 0x2f) break;  // end of track
    } else if (status == 0xf0 || status == 0xf7) {
      in.skip(in.varLength());
      running = 0;
    } else if (status >= 0xf0) {
      in.fail("a channel, meta or system-exclusive event");
    } else {
      const std::uint32_t kind = status & 0xf0;
      in.skip(kind == 0xc0 || kind == 0xd0 ? 1 : 2);
      running = status;
    }
  }
  return t;
}

/// Seconds at `tick` under a tempo map (120 bpm until the first tempo event).
double secondsAt(std::uint64_t tick, const std::map<std::uint64_t, std::uint32_t>& tempi,
                 double ticks_per_quarter) {
  double s = 0.0;
  std::uint64_t from = 0;
  double tempo = 500000.0;
  for (const auto& [at, us] : tempi) {
    if (at >= tick) break;
    s += static_cast<double>(at - from) * tempo / ticks_per_quarter * 1e-6;
    from = at;
    tempo = us;
  }
  return s + static_cast<double>(tick - from) * tempo / ticks_per_quarter * 1e-6;
}

}  // namespace

double midiPlayingTimeS(const std::filesystem::path& midi, const std::string& where) {
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(midi, ec);
  if (ec) throw Error(where + " '" + midi.string() + "': cannot read the file");
  if (bytes > kMaxMidiFileBytes)  // a song of ten minutes takes well under a megabyte
    throw Error(where + " '" + midi.string() + "': " + std::to_string(bytes) +
                " bytes; expected a MIDI file of at most 16 MB");
  std::ifstream f(midi, std::ios::binary);
  if (!f) throw Error(where + " '" + midi.string() + "': cannot read the file");
  const std::vector<unsigned char> data((std::istreambuf_iterator<char>(f)),
                                        std::istreambuf_iterator<char>());
  const std::string w = where + " '" + midi.string() + "'";
  Bytes header(data, 0, data.size(), w);
  if (data.size() < 14 || header.big(4) != 0x4d546864)  // "MThd"
    header.fail("an MThd header");
  const std::uint32_t header_length = header.big(4);
  if (header_length < 6) header.fail("a header of at least 6 bytes");
  const std::uint32_t format = header.big(2);
  (void)header.big(2);  // the track count: the chunks that follow are what counts
  const std::uint32_t division = header.big(2);
  if (format > 2) header.fail("format 0, 1 or 2");
  header.skip(header_length - 6);
  std::vector<Track> tracks;
  while (!header.done()) {
    const std::uint32_t type = header.big(4);
    const std::uint32_t length = header.big(4);
    const std::size_t from = header.at();
    header.skip(length);
    if (type == 0x4d54726b) tracks.push_back(readTrack(Bytes(data, from, from + length, w)));
  }
  if ((division & 0x8000) != 0) {  // SMPTE: frames a second and ticks a frame, no tempo
    const int fps = -static_cast<int>(static_cast<std::int8_t>(division >> 8));
    const std::uint32_t per_frame = division & 0xff;
    if (fps <= 0 || per_frame == 0) header.fail("an SMPTE division with frames and ticks");
    double longest = 0.0;
    double sum = 0.0;
    for (const auto& t : tracks) {
      const double s = static_cast<double>(t.end_tick) / (fps * static_cast<double>(per_frame));
      longest = std::max(longest, s);
      sum += s;
    }
    return format == 2 ? sum : longest;
  }
  if (division == 0) header.fail("a division of at least one tick a quarter note");
  const auto tpq = static_cast<double>(division);
  if (format == 2) {  // independent patterns, each with its own tempo, one after another
    double sum = 0.0;
    for (const auto& t : tracks) sum += secondsAt(t.end_tick, t.tempi, tpq);
    return sum;
  }
  std::map<std::uint64_t, std::uint32_t> tempi;  // one map for all tracks (format 0 and 1)
  std::uint64_t end = 0;
  for (const auto& t : tracks) {
    tempi.insert(t.tempi.begin(), t.tempi.end());
    end = std::max(end, t.end_tick);
  }
  return secondsAt(end, tempi, tpq);
}

}  // namespace avsa::sim
