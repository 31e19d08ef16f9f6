#include "avsa/sim/scenario.hpp"
#include "avsa/sim/scenario_player.hpp"
#include "avsa/sim/scene_model.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "../support/temp_dir.hpp"
#include "avsa/common/error.hpp"
#include "scenario_files.hpp"

namespace avsa::sim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using test::kObjects;
using test::loadError;
using test::writeScenario;

TEST(Scenario, TheShippedFluteViolinScenarioLoads) {
  const auto s = Scenario::load(fs::path(AVSA_MODELS_DIR) / "../scenarios/flute_violin.yaml");
  EXPECT_EQ(s.objects.size(), 2u);
  EXPECT_EQ(s.expect.focus_sequence.size(), 7u);
  EXPECT_EQ(s.robot.image_width, 640);
  ASSERT_NE(s.object("flute"), nullptr);
  EXPECT_DOUBLE_EQ(s.object("flute")->position_cm.x(), -123.0);
}

std::vector<ScenarioOverride> sets(std::initializer_list<const char*> specs) {
  std::vector<ScenarioOverride> v;
  for (const char* spec : specs) v.push_back(ScenarioOverride::parse(spec));
  return v;
}

const fs::path kShipped = fs::path(AVSA_MODELS_DIR) / "../scenarios/flute_violin.yaml";

std::string overrideError(std::initializer_list<const char*> specs) {
  try {
    (void)Scenario::load(kShipped, sets(specs));
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioOverride, EveryKindOfFieldCanBeSet) {
  const auto base = Scenario::load(kShipped);
  const auto s = Scenario::load(
      kShipped, sets({"objects.flute.position_cm=[-100,-39,183]",  // a list
                      "objects.violin.position_cm.2=150",          // one entry of a list
                      "audio.room_order=3",                        // a number in a mapping
                      "audio.motor_noise=false",                   // a boolean
                      "sensors.image=320x240",                     // text
                      "timeline.3.wait=2",                         // a list entry's field
                      "objects.violin.sound={f0_hz: 330, level_db_spl: 75}",  // a mapping
                      "teacher.2={sound_hz: 330, name: viola}",               // appended
                      "name=moved", "seed=7"}));
  EXPECT_EQ(s.object("flute")->position_cm, Eigen::Vector3d(-100, -39, 183));
  EXPECT_EQ(s.object("violin")->position_cm, Eigen::Vector3d(27, -38, 150));
  EXPECT_TRUE(s.robot.acoustics.room.enabled);
  EXPECT_EQ(s.robot.acoustics.room.max_order, 3);
  EXPECT_FALSE(s.robot.acoustics.motors.enabled);
  EXPECT_EQ(s.robot.image_width, 320);
  EXPECT_EQ(s.robot.image_height, 240);
  ASSERT_EQ(s.timeline[3].kind, ScenarioAction::Kind::kWait);
  EXPECT_DOUBLE_EQ(s.timeline[3].seconds, 2.0);
  EXPECT_DOUBLE_EQ(base.timeline[3].seconds, 1.5);
  const auto& tone = std::get<HarmonicTone>(s.object("violin")->sound->signal);
  EXPECT_DOUBLE_EQ(tone.f0_hz, 330.0);
  EXPECT_DOUBLE_EQ(s.object("violin")->sound->level_db_spl, 75.0);
  ASSERT_EQ(s.teacher.size(), 3u);
  EXPECT_EQ(s.teacher[2].name, "viola");
  EXPECT_EQ(s.name, "moved");
  EXPECT_EQ(s.seed, 7u);
  // A section the file does not have is created.
  const auto r = Scenario::load(kShipped, sets({"expect.vision_error_cm=2.5"}));
  EXPECT_DOUBLE_EQ(*r.expect.vision_error_cm, 2.5);
  // Nothing else changed.
  EXPECT_EQ(s.objects.size(), base.objects.size());
  EXPECT_EQ(s.timeline.size(), base.timeline.size());
  EXPECT_EQ(s.expect.focus_sequence, base.expect.focus_sequence);
}

TEST(ScenarioOverride, LightingIsReadAndBadValuesNamed) {
  const auto s = Scenario::load(kShipped, sets({"lighting.scale=0.5", "lighting.rotate_deg=45",
                                                "lighting.tint=[1, 0.9, 0.8]"}));
  EXPECT_DOUBLE_EQ(s.robot.lighting.scale, 0.5);
  EXPECT_DOUBLE_EQ(s.robot.lighting.rotate_deg, 45.0);
  EXPECT_EQ(s.robot.lighting.tint, (std::array<double, 3>{1.0, 0.9, 0.8}));
  const auto plain = Scenario::load(kShipped);
  EXPECT_DOUBLE_EQ(plain.robot.lighting.scale, 1.0);
  const std::string file = kShipped.string();
  EXPECT_EQ(overrideError({"lighting.scale=9"}),
            file + ": --set lighting.scale=9: lighting.scale: expected 0.05 to 4");
  EXPECT_EQ(overrideError({"lighting.tint=[1, 2]"}),
            file + ": --set lighting.tint=[1, 2]: lighting.tint: expected three factors [r, g, b]");
  EXPECT_EQ(overrideError({"lighting.tint=[1, 3, 1]"}),
            file +
                ": --set lighting.tint=[1, 3, 1]: lighting.tint: expected three factors 0 to 2 "
                "(r, g, b)");
  EXPECT_THAT(overrideError({"lighting.colour=red"}),
              HasSubstr("lighting.colour: expected one of the known keys"));
}

TEST(ScenarioOverride, BadOverridesGetTheFilesFieldErrorsNamingTheSet) {
  const std::string file = kShipped.string();
  EXPECT_EQ(overrideError({"audio.room_order=9"}),
            file + ": --set audio.room_order=9: audio.room_order: expected an integer 0 to 6");
  EXPECT_EQ(overrideError({"sensors.camera.read_noise=-1"}),
            file +
                ": --set sensors.camera.read_noise=-1: sensors.camera.read_noise: expected 0 "
                "to 64 grey levels");
  EXPECT_THAT(overrideError({"sensors.camera.gain=2"}),
              HasSubstr("sensors.camera.gain: expected one of the known keys"));
  EXPECT_EQ(overrideError({"objects.flute.position_cm.1=up"}),
            file +
                ": --set objects.flute.position_cm.1=up: objects.flute.position_cm[1]: expected "
                "a number");
  EXPECT_EQ(overrideError({"objects.flute.position_cm=[1, 2]"}),
            file +
                ": --set objects.flute.position_cm=[1, 2]: objects.flute.position_cm: expected "
                "a list of three numbers [x, y, z]");
  EXPECT_THAT(overrideError({"objects.flute.colr=red"}),
              HasSubstr("--set objects.flute.colr=red: objects.flute.colr: expected one of the "
                        "known keys"));
  EXPECT_THAT(overrideError({"timeline.3.wait=-1"}),
              HasSubstr("--set timeline.3.wait=-1: timeline[3].wait: expected a positive number"));
  EXPECT_THAT(overrideError({"timeline.40.wait=1"}),
              HasSubstr("--set timeline.40.wait=1: timeline is a list of 28 entries"));
  EXPECT_THAT(overrideError({"name.first=x"}), HasSubstr("name is a single value"));
  EXPECT_THAT(overrideError({"objects.flute.position_cm=[1, 2"}),
              HasSubstr("the value is not valid YAML"));
  EXPECT_THAT(overrideError({"expect.focus_sequence=[violin]"}),
              HasSubstr("--set expect.focus_sequence=[violin]: expect.focus_sequence: expected "
                        "one name per `key` of the timeline (7)"));
  // The spec itself.
  for (const char* bad : {"noequals", "=1", "a..b=1", ".a=1", "a.=1"}) {
    try {
      (void)ScenarioOverride::parse(bad);
      ADD_FAILURE() << bad;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("expected PATH=VALUE")) << bad;
    }
  }
  // Errors in the file itself still give its line (no --set involved).
  EXPECT_THAT(overrideError({"audio.room_order=2"}), testing::IsEmpty());
}

TEST(Scenario, MalformedFilesNameTheFileLineAndField) {
  // Line numbers count the model line the helper writes first.
  EXPECT_THAT(loadError("unknown.yaml", kObjects + "timeline:\n  - wait: 1\ncolour: red\n"),
              HasSubstr("unknown.yaml:7: scenario.colour"));
  EXPECT_THAT(loadError("type.yaml", kObjects + "seed: one\ntimeline:\n  - wait: 1\n"),
              HasSubstr("type.yaml:5: seed: expected a whole number from 0 to 2^53"));
  EXPECT_THAT(loadError("seed.yaml", kObjects + "seed: -2\ntimeline:\n  - wait: 1\n"),
              HasSubstr("seed.yaml:5: seed: expected a whole number from 0 to 2^53"));
  EXPECT_THAT(loadError("missing.yaml", kObjects + "timeline:\n  - play: cello\n"),
              HasSubstr("missing.yaml:6: timeline[0].play: expected the name of an object"));
  EXPECT_THAT(loadError("action.yaml", kObjects + "timeline:\n  - dance: 3\n"),
              HasSubstr("timeline[0]: expected one of the actions"));
  EXPECT_THAT(
      loadError("vec.yaml", "objects:\n  violin: {position_cm: [1, 2]}\ntimeline:\n  - wait: 1\n"),
      HasSubstr("vec.yaml:3: objects.violin.position_cm: expected a list of three"));
  EXPECT_THAT(
      loadError("keys.yaml", kObjects + "timeline:\n  - key: '0'\nexpect:\n  focus_sequence: "
                                        "[violin, flute]\n"),
      HasSubstr("expect.focus_sequence: expected one name per `key` of the timeline (1)"));
  EXPECT_THAT(
      loadError("size.yaml", kObjects + "sensors: {image: 640*480}\ntimeline:\n  - wait: 1\n"),
      HasSubstr("sensors.image: expected WIDTHxHEIGHT"));
  EXPECT_THAT(
      loadError("speed.yaml", kObjects + "timeline:\n  - move: {object: violin, by_cm: [1, 0, 0], "
                                         "speed_cm_s: -2}\n"),
      HasSubstr("timeline[0].move.speed_cm_s: expected a positive number"));
  const fs::path missing = fs::temp_directory_path() / "avsa_no_such_scenario.yaml";
  try {
    (void)Scenario::load(missing);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot read the scenario file"));
  }
}

TEST(Scenario, ARoomIsReadWithItsSurfacesBandsAirAndTail) {
  const auto s = Scenario::load(
      writeScenario("room.yaml", kObjects + "audio:\n"
                                            "  room:\n"
                                            "    world_min_m: [-3, -2.5, 0]\n"
                                            "    world_max_m: [4, 3, 2.8]\n"
                                            "    max_order: 14\n"
                                            "    absorption:\n"
                                            "      walls: 0.05\n"
                                            "      x_max: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]\n"
                                            "      floor: 0.4\n"
                                            "      ceiling: [0.6, 0.6, 0.6, 0.6, 0.6, 0.6, 0.6]\n"
                                            "    air: {temperature_c: 25, humidity_percent: 30}\n"
                                            "timeline:\n  - wait: 1\n"));
  const RoomConfig& room = s.robot.acoustics.room;
  EXPECT_TRUE(room.enabled);
  EXPECT_EQ(room.max_order, 14);
  EXPECT_DOUBLE_EQ(room.min_corner.x(), -3.0);
  EXPECT_DOUBLE_EQ(room.max_corner.z(), 2.8);
  EXPECT_DOUBLE_EQ(room.absorption[0][3], 0.05);  // x_min: the walls' value
  EXPECT_DOUBLE_EQ(room.absorption[1][6], 0.7);   // x_max at 8 kHz
  EXPECT_DOUBLE_EQ(room.absorption[3][0], 0.05);  // y_max
  EXPECT_DOUBLE_EQ(room.absorption[4][2], 0.4);   // the floor, every band
  EXPECT_DOUBLE_EQ(room.absorption[5][5], 0.6);
  EXPECT_TRUE(room.air.enabled);
  EXPECT_DOUBLE_EQ(room.air.temperature_c, 25.0);
  EXPECT_DOUBLE_EQ(room.air.humidity_percent, 30.0);
  EXPECT_DOUBLE_EQ(room.air.pressure_kpa, 101.325);  // the default
  EXPECT_TRUE(room.late_tail);                       // the default with room:
  // The legacy key keeps its meaning: image sources only, lossless air.
  const auto legacy = Scenario::load(
      writeScenario("order.yaml", kObjects + "audio: {room_order: 3}\ntimeline:\n  - wait: 1\n"));
  EXPECT_EQ(legacy.robot.acoustics.room.max_order, 3);
  EXPECT_FALSE(legacy.robot.acoustics.room.late_tail);
  EXPECT_FALSE(legacy.robot.acoustics.room.air.enabled);
}

TEST(Scenario, ABadRoomNamesTheLineAndTheField) {
  const auto bad = [&](const std::string& name, const std::string& room) {
    return loadError(name, kObjects + "audio:\n  room:\n" + room + "timeline:\n  - wait: 1\n");
  };
  EXPECT_THAT(bad("bands.yaml", "    absorption: [0.1, 0.2, 0.3]\n"),
              HasSubstr("bands.yaml:7: audio.room.absorption: expected an energy absorption "
                        "0..1, or a list of 7"));
  EXPECT_THAT(bad("range.yaml", "    absorption: 1.5\n"),
              HasSubstr("range.yaml:7: audio.room.absorption: expected an energy absorption"));
  EXPECT_THAT(bad("surface.yaml", "    absorption: {walls: 0.1, floor: 0.2}\n"),
              HasSubstr("audio.room.absorption.ceiling: expected an absorption for every "
                        "surface (ceiling is missing)"));
  EXPECT_THAT(bad("order.yaml", "    max_order: 21\n"),
              HasSubstr("order.yaml:7: audio.room.max_order: expected an integer 0 to 20"));
  EXPECT_THAT(bad("corner.yaml", "    world_min_m: [0, 0, 0]\n    world_max_m: [3, -1, 2]\n"),
              HasSubstr("corner.yaml:8: audio.room.world_max_m: expected a corner above"));
  EXPECT_THAT(bad("air.yaml", "    air: {humidity_percent: 120}\n"),
              HasSubstr("air.yaml:7: audio.room.air.humidity_percent: expected 0 to 100 %"));
  EXPECT_THAT(bad("key.yaml", "    absorbtion: 0.2\n"),
              HasSubstr("key.yaml:7: audio.room.absorbtion: expected one of the known keys"));
  EXPECT_THAT(loadError("both.yaml", kObjects + "audio:\n  room_order: 3\n  room: {}\n"
                                                "timeline:\n  - wait: 1\n"),
              HasSubstr("both.yaml:6: audio.room_order: expected no room_order beside room:"));
}

TEST(Scenario, InstrumentAndSpeechSoundsAreReadAndBadOnesNamed) {
  const auto scenario = [](const std::string& sound) {
    return "objects:\n  violin: {body: violin, position_cm: [27, -38, 183], sound: " + sound +
           "}\ntimeline:\n  - wait: 1\n";
  };
  const auto s = Scenario::load(writeScenario(
      "instrument.yaml",
      scenario("{instrument: {program: cello, notes: [{key: C#3, start_s: 0.5, duration_s: 2, "
               "velocity: 90}, {key: 62}], vibrato_cents: 25}, level_db_spl: 72}")));
  const auto& in = std::get<InstrumentSignal>(s.objects.at(0).sound->signal);
  EXPECT_EQ(in.program, 42);
  ASSERT_EQ(in.notes.size(), 2u);
  EXPECT_EQ(in.notes[0].key, 49);  // C#3: 12 (3 + 1) + 1
  EXPECT_EQ(in.notes[0].velocity, 90);
  EXPECT_DOUBLE_EQ(in.notes[0].start_s, 0.5);
  EXPECT_EQ(in.notes[1].key, 62);
  EXPECT_DOUBLE_EQ(in.vibrato_cents, 25.0);
  const auto t = Scenario::load(writeScenario(
      "speech.yaml", scenario("{speech: {text: \"hello there\", voice: en+f3, pitch: 60}}")));
  const auto& sp = std::get<SpeechSignal>(t.objects.at(0).sound->signal);
  EXPECT_EQ(sp.text, "hello there");
  EXPECT_EQ(sp.voice, "en+f3");
  EXPECT_EQ(sp.pitch, 60);
  EXPECT_THAT(loadError("key.yaml", scenario("{instrument: {notes: [{key: H4}]}}")),
              HasSubstr("key.yaml:3: objects.violin.sound.instrument.notes[0].key: expected a "
                        "MIDI key 0..127 or a note name"));
  EXPECT_THAT(loadError("prog.yaml", scenario("{instrument: {program: 128, notes: [{key: 60}]}}")),
              HasSubstr("prog.yaml:3: objects.violin.sound.instrument.program: expected a GM "
                        "program 0..127"));
  EXPECT_THAT(loadError("none.yaml", scenario("{instrument: {program: 40}}")),
              HasSubstr("objects.violin.sound.instrument: expected exactly one of notes and midi"));
  EXPECT_THAT(loadError("midi.yaml", scenario("{instrument: {midi: no_such.mid}}")),
              HasSubstr("objects.violin.sound.instrument.midi: expected an existing file"));
  EXPECT_THAT(loadError("wpm.yaml", scenario("{speech: {text: hi, words_per_minute: 20}}")),
              HasSubstr("wpm.yaml:3: objects.violin.sound.speech.words_per_minute: expected an "
                        "integer 80 to 450"));
  // Directivity: facing the robot by default, or a report-frame direction.
  const auto d = Scenario::load(
      writeScenario("dir.yaml", scenario("{preset: violin, directivity: instrument}")));
  const Directivity& dd = d.objects.at(0).sound->directivity;
  EXPECT_EQ(dd.pattern, Directivity::Pattern::kInstrument);
  const Eigen::Vector3d to_robot =
      (robot::ReportFrame::worldFromReportRotation() * -Eigen::Vector3d(27, -38, 183)).normalized();
  EXPECT_NEAR((dd.facing_world - to_robot).norm(), 0.0, 1e-12);
  const auto e = Scenario::load(writeScenario(
      "dir2.yaml",
      scenario("{preset: violin, directivity: {pattern: cardioid, facing: [1, 0, 0]}}")));
  const Eigen::Vector3d right =
      robot::ReportFrame::worldFromReportRotation() * Eigen::Vector3d::UnitX();
  EXPECT_NEAR((e.objects.at(0).sound->directivity.facing_world - right).norm(), 0.0, 1e-12);
  EXPECT_THAT(loadError("dir3.yaml", scenario("{preset: violin, directivity: figure8}")),
              HasSubstr("dir3.yaml:3: objects.violin.sound.directivity: expected omni, cardioid, "
                        "supercardioid or instrument"));
  // A focus may be the robot's name for a sound without pitch; other unknown names are errors.
  const auto focus = [&](const std::string& name) {
    return scenario("violin") + "  - key: a\nexpect:\n  focus_sequence: [" + name + "]\n";
  };
  EXPECT_NO_THROW((void)Scenario::load(writeScenario("f1.yaml", focus("sound 1"))));
  EXPECT_THAT(loadError("f2.yaml", focus("sound 0")),
              HasSubstr("expected the name of an object of `objects`, `sound N` or `any`"));
  EXPECT_THAT(loadError("f3.yaml", focus("drum")),
              HasSubstr("expected the name of an object of `objects`, `sound N` or `any`"));
  EXPECT_THAT(loadError("two.yaml", scenario("{speech: hi, noise: white}")),
              HasSubstr("expected exactly one of preset, f0_hz, wav, noise, instrument, speech"));
}

TEST(ScenarioPlayer, MovesObjectsAtTheirSpeedAndPlaysSoundsOnTheTimeline) {
  const auto s = Scenario::load(writeScenario(
      "player.yaml", kObjects + "timeline:\n"
                                "  - key: start\n"
                                "  - play: violin\n"
                                "  - move: {object: violin, by_cm: [-50, 0, 0], speed_cm_s: 25}\n"
                                "  - key: moved\n"
                                "  - stop: violin\n"
                                "  - wait: 0.5\n"
                                "  - key: end\n"));
  auto cfg = s.robot;
  cfg.image_width = 64;
  cfg.image_height = 48;
  cfg.sounds = ScenarioPlayer::sounds(s);
  SimRobot robot(s.model, cfg);
  ScenarioPlayer player(s, robot);
  const auto& rf = robot.world().reportFrame();
  // Start positions are the scenario's, in the report frame.
  EXPECT_LT((rf.fromWorldCm(player.objectWorld("violin")) - Eigen::Vector3d(27, -38, 183)).norm(),
            1e-6);
  std::vector<std::pair<double, double>> x_of_t;  // (t, report x cm) while it moves
  while (!player.finished()) {
    player.update();
    if (player.playing("violin"))
      x_of_t.emplace_back(robot.now(), rf.fromWorldCm(player.objectWorld("violin")).x());
    robot.advance(0.01);
    (void)robot.readAudio();
  }
  ASSERT_EQ(player.keys().size(), 3u);
  // 50 cm at 25 cm/s: 2 s, to the tick.
  EXPECT_NEAR(player.keys()[1].second - player.keys()[0].second, 2.0, 0.011);
  EXPECT_NEAR(player.keys()[2].second - player.keys()[1].second, 0.5, 0.011);
  EXPECT_NEAR(rf.fromWorldCm(player.objectWorld("violin")).x(), -23.0, 1e-6);
  // At the speed all the way: x = 27 - 25 t while it moves.
  int checked = 0;
  for (const auto& [t, x] : x_of_t) {
    if (t > 2.0) break;
    EXPECT_NEAR(x, 27.0 - 25.0 * t, 0.01) << t;
    ++checked;
  }
  EXPECT_GE(checked, 190);
  EXPECT_FALSE(player.playing("violin"));
}

TEST(SceneModel, ObjectsWithAShapeAreAddedWithTheirSizeAndColour) {
  const auto s = Scenario::load(writeScenario(
      "shapes.yaml",
      "objects:\n"
      "  cello: {shape: rectangle, size_cm: [20, 10], colour: red, position_cm: [0, 0, 150]}\n"
      "  bell: {shape: disc, size_cm: 12, colour: [0.1, 0.2, 0.8], position_cm: [-40, 0, 150]}\n"
      "timeline:\n  - wait: 0.1\n"));
  auto cfg = s.robot;
  cfg.image_width = 640;
  cfg.image_height = 480;
  std::filesystem::path generated;
  std::optional<SimRobot> robot;
  {
    const SceneModel scene(s);
    generated = scene.path();
    EXPECT_TRUE(fs::exists(generated));
    robot.emplace(scene.path(), cfg);
  }
  EXPECT_FALSE(fs::exists(generated));  // the generated copy is gone once loaded
  ScenarioPlayer player(s, *robot);
  const auto frame = robot->captureStereo();
  const cv::Mat& img = frame.left.rgb;
  // The cello's centre projects to its pixel; count its red pixels along that row and column.
  const auto& cam = frame.left;
  const Eigen::Vector3d p = cam.world_from_camera.inverse() * player.objectWorld("cello");
  const Eigen::Vector2d uv = cam.intrinsics.project(p);
  const int u = static_cast<int>(std::lround(uv.x()));
  const int v = static_cast<int>(std::lround(uv.y()));
  const auto red = [&](int x, int y) {
    const auto c = img.at<cv::Vec3b>(y, x);
    return c[0] > 120 && c[1] < 60 && c[2] < 60;
  };
  ASSERT_TRUE(red(u, v));
  int w = 0;
  int h = 0;
  for (int x = 0; x < img.cols; ++x) w += red(x, v) ? 1 : 0;
  for (int y = 0; y < img.rows; ++y) h += red(u, y) ? 1 : 0;
  const double z = p.z() - 0.005;  // the plate's front face
  EXPECT_NEAR(w, cam.intrinsics.fx * 0.20 / z, 2.0);
  EXPECT_NEAR(h, cam.intrinsics.fy * 0.10 / z, 2.0);
  // The blue disc: 12 cm across.
  const Eigen::Vector3d q = cam.world_from_camera.inverse() * player.objectWorld("bell");
  const Eigen::Vector2d uq = cam.intrinsics.project(q);
  int d = 0;
  for (int x = 0; x < img.cols; ++x) {
    const auto c = img.at<cv::Vec3b>(static_cast<int>(std::lround(uq.y())), x);
    d += c[2] > 120 && c[0] < 60 ? 1 : 0;
  }
  EXPECT_NEAR(d, cam.intrinsics.fx * 0.12 / (q.z() - 0.005), 2.0);
  // A shape needs a size, and a body of the model cannot be given one.
  EXPECT_THAT(loadError("nosize.yaml",
                        "objects:\n  x: {shape: triangle, position_cm: [0, 0, 100]}\n"
                        "timeline:\n  - wait: 1\n"),
              HasSubstr("objects.x.size_cm: expected a size"));
  EXPECT_THAT(loadError("both.yaml",
                        "objects:\n  x: {shape: disc, size_cm: 5, body: violin, "
                        "position_cm: [0, 0, 100]}\ntimeline:\n  - wait: 1\n"),
              HasSubstr("objects.x.body: expected no body with a shape"));
  EXPECT_THAT(loadError("colour.yaml",
                        "objects:\n  x: {shape: disc, size_cm: 5, colour: mauve, "
                        "position_cm: [0, 0, 100]}\ntimeline:\n  - wait: 1\n"),
              HasSubstr("objects.x.colour: expected [r, g, b]"));
}

}  // namespace
}  // namespace avsa::sim
