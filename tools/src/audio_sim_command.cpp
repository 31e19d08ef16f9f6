// avsa audio-sim SCENE --source BODY:KIND[@DB][/START-STOP] ... --seconds N --out FILE.wav
#include <memory>

#include "avsa/experiment/audio_simulation.hpp"
#include "avsa/sim/acoustics.hpp"
#include "commands.hpp"

namespace avsa::tools {

void addAudioSimCommand(CLI::App& app) {
  auto o = std::make_shared<experiment::AudioSimulationOptions>();
  CLI::App* cmd = app.add_subcommand(
      "audio-sim", "Simulate the four microphone channels of a scene and write them to a WAV file");
  cmd->add_option("SCENE", o->scene, "MJCF scene (e.g. models/flute_violin.xml)")->required();
  cmd->add_option("--source", o->sources,
                  "BODY:KIND[@DB_SPL][/START-STOP]; KIND: flute, violin, white, pink, tone=F0, "
                  "wav=FILE, midi=FILE (General MIDI), say=TEXT (eSpeak NG) (repeatable), e.g. "
                  "violin:violin@80/0.5-2.5");
  cmd->add_option("--seconds", o->seconds, "Duration in seconds")->capture_default_str();
  cmd->add_option("--out", o->out,
                  "Output WAV (a JSON sidecar with the geometry is written beside it)")
      ->required();
  cmd->add_option("--seed", o->seed, "Seed of every random source")
      ->capture_default_str()
      ->check(seedCheck());
  cmd->add_option("--head", o->head, "Head model: sphere (rigid sphere) or none (free field)")
      ->capture_default_str();
  cmd->add_option("--room", o->room_order,
                  "Shoebox room (the flute/violin room, absorption 0.3): image-source order "
                  "(0 = free field)")
      ->capture_default_str()
      ->check(CLI::Range(0, sim::RoomConfig::kMaxOrder));
  cmd->add_flag("--late-tail", o->late_tail,
                "Continue the room's image sources with a late reverberation tail");
  cmd->add_flag("--air", o->air, "Air absorption in the room (ISO 9613-1, 20 C, 50 %)");
  cmd->add_option("--room-file", o->room_file,
                  "A room file: a scenario's audio.room mapping (corners, order, absorption per "
                  "surface and band, air conditions, tail; docs/acoustics.md), instead of "
                  "--room, --late-tail and --air");
  cmd->add_flag("--no-motor-noise", o->no_motor_noise, "Silence the motors");
  cmd->add_option("--self-noise", o->self_noise_dbfs, "Microphone self-noise, dBFS RMS")
      ->capture_default_str();
  cmd->add_option("--joint", o->joints,
                  "Command a joint to NAME=DEGREES (repeatable) at --joints-at");
  cmd->add_option("--joints-at", o->joints_at, "When the --joint commands are given, seconds")
      ->capture_default_str();
  cmd->callback([o] {
    o->progress = true;
    experiment::simulateAudio(*o);
  });
}

}  // namespace avsa::tools
