#pragma once
// Standard MIDI files written by the tests (format 0, one track), for the instrument sources.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <vector>

namespace avsa::test {

/// A MIDI variable-length quantity (7 bits a byte, most significant first).
inline std::vector<unsigned char> midiVarLength(std::uint32_t v) {
  std::vector<unsigned char> out{static_cast<unsigned char>(v & 0x7f)};
  while ((v >>= 7) != 0) out.insert(out.begin(), static_cast<unsigned char>(0x80 | (v & 0x7f)));
  return out;
}

/// Writes a format-0 file of one track (`events`, without the end-of-track event) at
/// `ticks_per_quarter` (120 bpm unless the events set a tempo: 0.5 s a quarter).
inline void writeMidiFile(const std::filesystem::path& path, std::vector<unsigned char> events,
                          int ticks_per_quarter = 480) {
  events.insert(events.end(), {0x00, 0xFF, 0x2F, 0x00});
  const auto n = static_cast<std::uint32_t>(events.size());
  std::vector<unsigned char> file = {'M',
                                     'T',
                                     'h',
                                     'd',
                                     0,
                                     0,
                                     0,
                                     6,
                                     0,
                                     0,
                                     0,
                                     1,
                                     static_cast<unsigned char>(ticks_per_quarter >> 8),
                                     static_cast<unsigned char>(ticks_per_quarter & 0xff),
                                     'M',
                                     'T',
                                     'r',
                                     'k',
                                     static_cast<unsigned char>(n >> 24),
                                     static_cast<unsigned char>(n >> 16),
                                     static_cast<unsigned char>(n >> 8),
                                     static_cast<unsigned char>(n)};
  file.insert(file.end(), events.begin(), events.end());
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(file.data()), static_cast<std::streamsize>(file.size()));
}

/// Key `key` on at 0 and off after `seconds` (at 120 bpm and 480 ticks a quarter: 960 a second).
inline std::vector<unsigned char> midiOneNote(int key, double seconds) {
  std::vector<unsigned char> e = {0x00, 0xC0, 40, 0x00, 0x90, static_cast<unsigned char>(key), 100};
  const auto off = midiVarLength(static_cast<std::uint32_t>(seconds * 960.0));
  e.insert(e.end(), off.begin(), off.end());
  e.insert(e.end(), {0x80, static_cast<unsigned char>(key), 64});
  return e;
}

}  // namespace avsa::test
