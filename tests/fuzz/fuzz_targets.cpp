#include "fuzz_targets.hpp"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "../support/temp_dir.hpp"
#include "avsa/attention/knowledge.hpp"
#include "avsa/common/error.hpp"
#include "avsa/drivers/modbus_motors.hpp"
#include "avsa/drivers/visca.hpp"
#include "avsa/experiment/sweep.hpp"
#include "avsa/robot/session.hpp"
#include "avsa/robot/wav.hpp"
#include "avsa/sim/acoustics.hpp"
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

int sweepFile(const std::uint8_t* data, std::size_t size) {
  // Beside a scenario file it can name ("scenarios: s.yaml"); planning stops short of loading
  // the scenario for every job (the scenario target fuzzes that), but every job is built.
  const auto p = put("sweep.yaml", data, size);
  if (!fs::exists(scratch() / "s.yaml"))
    std::ofstream(scratch() / "s.yaml") << "model: scene.xml\ntimeline:\n  - key: \"0\"\n";
  return expectingOnlyBadInput([&] {
    const auto sweep = experiment::sweep::Sweep::load(p);
    const std::size_t n = sweep.jobCount();
    for (std::size_t i = 0; i < std::min<std::size_t>(n, 16); ++i) {
      const auto job = sweep.job(i);
      (void)experiment::sweep::Job::fromJson(job.toJson(), p, 1);
      (void)job.runArguments(scratch() / "out");
    }
  });
}

int scenarioOverrides(const std::uint8_t* data, std::size_t size) {
  const fs::path base = scratch() / "overridden.yaml";
  if (!fs::exists(base)) {
    std::ofstream(scratch() / "scene.xml") << "<mujoco/>\n";
    std::ofstream(base)
        << "model: scene.xml\n"
           "audio:\n  room: {world_min_m: [-4, -3.5, 0], world_max_m: [3.5, 3.5, 3], "
           "max_order: 3}\n"
           "objects:\n"
           "  violin: {body: violin, position_cm: [27, -38, 183], sound: {instrument: "
           "{program: 40, notes: [{key: G3, start_s: 0, duration_s: 1}]}}}\n"
           "  talker: {body: flute, position_cm: [-50, -38, 183], sound: {speech: "
           "{text: hello}}}\n"
           "timeline:\n"
           "  - parallel:\n"
           "      - [{move: {object: violin, by_cm: [10, 0, 0], speed_cm_s: 20}}]\n"
           "      - [{play: {object: talker, after_s: 0.5}}]\n"
           "  - key: \"1\"\n";
  }
  const std::string text(reinterpret_cast<const char*>(data), size);
  return expectingOnlyBadInput([&] {
    std::vector<sim::ScenarioOverride> overrides;
    std::size_t from = 0;
    while (from < text.size() && overrides.size() < 16) {
      const auto end = std::min(text.find('\n', from), text.size());
      overrides.push_back(sim::ScenarioOverride::parse(text.substr(from, end - from)));
      from = end + 1;
    }
    (void)sim::Scenario::load(base, overrides);
  });
}

int midiFile(const std::uint8_t* data, std::size_t size) {
  const auto p = put("input.mid", data, size);
  return expectingOnlyBadInput([&] { (void)sim::midiPlayingTimeS(p, "fuzz.midi"); });
}

Target target(std::string_view name) {
  if (name == "wav") return wavReader;
  if (name == "scenario") return scenarioFile;
  if (name == "knowledge") return knowledgeFile;
  if (name == "object_model") return objectModelFile;
  if (name == "replay") return replaySession;
  if (name == "visca") return viscaReply;
  if (name == "modbus") return modbusRegisters;
  if (name == "sweep") return sweepFile;
  if (name == "set") return scenarioOverrides;
  if (name == "midi") return midiFile;
  return nullptr;
}

}  // namespace avsa::fuzz
