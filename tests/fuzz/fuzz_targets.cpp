#include "fuzz_targets.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "../support/temp_dir.hpp"
#include "avsa/attention/knowledge.hpp"
#include "avsa/common/error.hpp"
#include "avsa/drivers/modbus_motors.hpp"
#include "avsa/drivers/visca.hpp"
#include "avsa/robot/session.hpp"
#include "avsa/robot/wav.hpp"
#include "avsa/sim/scenario.hpp"
#include "avsa/vision/object_model.hpp"

namespace avsa::fuzz {
namespace {

namespace fs = std::filesystem;

/// A private scratch folder for this process (inputs are files to the readers).
const fs::path& scratch() {
  return avsa::test::processTempDir("avsa_fuzz");
}

fs::path put(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const fs::path p = scratch() / name;
  std::ofstream(p, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return p;
}

template <typename F>
int expectingOnlyBadInput(F&& f) {
  try {
    f();
  } catch (const Error&) {  // bad input, reported as such: the expected outcome
  }
  return 0;
}

}  // namespace

int wavReader(const std::uint8_t* data, std::size_t size) {
  const auto p = put("input.wav", data, size);
  return expectingOnlyBadInput([&] { (void)robot::readAudioWav(p); });
}

int scenarioFile(const std::uint8_t* data, std::size_t size) {
  // Beside a model file, so that inputs can name one ("model: scene.xml").
  const auto p = put("scenario.yaml", data, size);
  if (!fs::exists(scratch() / "scene.xml")) std::ofstream(scratch() / "scene.xml") << "<mujoco/>\n";
  return expectingOnlyBadInput([&] { (void)sim::Scenario::load(p); });
}

int knowledgeFile(const std::uint8_t* data, std::size_t size) {
  const auto p = put("knowledge.yaml", data, size);
  return expectingOnlyBadInput([&] { (void)attention::KnowledgeBase::load(p); });
}

int objectModelFile(const std::uint8_t* data, std::size_t size) {
  const auto p = put("model.yaml", data, size);
  return expectingOnlyBadInput([&] { (void)vision::loadObjectModel(p); });
}

int replaySession(const std::uint8_t* data, std::size_t size) {
  // The input is the session's text files, separated by lines "---": session.json,
  // frames.jsonl, joints.jsonl, audio_blocks.jsonl; audio.wav is a valid short recording.
  const fs::path dir = scratch() / "session";
  fs::create_directories(dir);
  const std::string text(reinterpret_cast<const char*>(data), size);
  const char* names[] = {"session.json", "frames.jsonl", "joints.jsonl", "audio_blocks.jsonl"};
  std::size_t from = 0;
  for (const char* name : names) {
    const auto sep = text.find("\n---\n", from);
    const std::string part =
        text.substr(from, sep == std::string::npos ? std::string::npos : sep - from);
    std::ofstream(dir / name, std::ios::binary | std::ios::trunc) << part;
    from = sep == std::string::npos ? text.size() : sep + 5;
  }
  if (!fs::exists(dir / "audio.wav")) {
    robot::AudioBlock b;
    for (auto& c : b.channels) c.assign(4800, 0.0f);
    robot::writeAudioWavAtomically(dir / "audio.wav", b);
  }
  return expectingOnlyBadInput([&] { robot::ReplayRobot replay(dir); });
}

int viscaReply(const std::uint8_t* data, std::size_t size) {
  return expectingOnlyBadInput([&] {
    const auto r = drivers::visca::decodeReply({data, size});
    if (r.kind == drivers::visca::Reply::Kind::kInquiry) {
      try {
        (void)drivers::visca::panTiltUnits(r);
      } catch (const Error&) {
      }
      (void)drivers::visca::zoomUnits(r);
    }
  });
}

int modbusRegisters(const std::uint8_t* data, std::size_t size) {
  std::vector<std::uint16_t> regs(size / 2);
  for (std::size_t i = 0; i < regs.size(); ++i)
    regs[i] = static_cast<std::uint16_t>(data[2 * i] | (data[2 * i + 1] << 8));
  return expectingOnlyBadInput([&] { (void)drivers::decodeJointRegisters(regs); });
}

Target target(std::string_view name) {
  if (name == "wav") return wavReader;
  if (name == "scenario") return scenarioFile;
  if (name == "knowledge") return knowledgeFile;
  if (name == "object_model") return objectModelFile;
  if (name == "replay") return replaySession;
  if (name == "visca") return viscaReply;
  if (name == "modbus") return modbusRegisters;
  return nullptr;
}

}  // namespace avsa::fuzz
