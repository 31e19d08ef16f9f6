#pragma once
// The readers of untrusted input, as fuzz targets: each takes any bytes, lets avsa::Error (bad
// input, exit 1) through as a normal outcome and anything else (a bug, exit 3) out. libFuzzer
// drives them (`fuzz` preset, clang-14); avsa_fuzz_replay_tests runs their corpora in the
// normal suite.
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace avsa::fuzz {

using Target = int (*)(const std::uint8_t* data, std::size_t size);

int wavReader(const std::uint8_t* data, std::size_t size);        ///< a .wav file
int scenarioFile(const std::uint8_t* data, std::size_t size);     ///< a scenario YAML
int knowledgeFile(const std::uint8_t* data, std::size_t size);    ///< a knowledge YAML
int objectModelFile(const std::uint8_t* data, std::size_t size);  ///< an object model YAML
int replaySession(const std::uint8_t* data, std::size_t size);    ///< a session's JSON files
int viscaReply(const std::uint8_t* data, std::size_t size);       ///< VISCA reply packets
int modbusRegisters(const std::uint8_t* data, std::size_t size);  ///< a register block
int sweepFile(const std::uint8_t* data, std::size_t size);        ///< a sweep YAML
/// `--set PATH=VALUE` overrides (one a line) of a scenario with a room, an instrument, speech
/// and a parallel timeline.
int scenarioOverrides(const std::uint8_t* data, std::size_t size);
int midiFile(const std::uint8_t* data, std::size_t size);  ///< a standard MIDI file

/// By name (the corpus folders' names): wav, scenario, knowledge, object_model, replay,
/// visca, modbus. nullptr for another name.
Target target(std::string_view name);

}  // namespace avsa::fuzz
