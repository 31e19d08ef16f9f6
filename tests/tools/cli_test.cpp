// End-to-end checks of the avsa executable: exit codes, error messages, files written.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "avsa/robot/wav.hpp"
#include "run_cli.hpp"

namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;

using Result = avsa::test::CliResult;

Result runAvsa(const std::string& args) {
  return avsa::test::runCommand(std::string(AVSA_CLI) + " " + args);
}

fs::path tempDir() {
  const fs::path d = fs::temp_directory_path() / ("avsa_cli_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

const std::string kScene = AVSA_MODELS_DIR "/flute_violin.xml";

TEST(Cli, VersionNamesTheProjectAndMujoco) {
  const auto r = runAvsa("--version");
  EXPECT_EQ(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("avsa "));
  EXPECT_THAT(r.output, HasSubstr("MuJoCo 2.2.2"));
}

TEST(Cli, RenderStereoWritesBothCamerasSideBySideAndTheirIntrinsics) {
  const fs::path dir = tempDir();
  const auto r =
      runAvsa("render " + kScene + " --stereo --size 320x240 --out " + (dir / "s.png").string() +
              " --info " + (dir / "s.json").string() + " --zoom 2");
  ASSERT_EQ(r.status, 0) << r.output;
  const cv::Mat png = cv::imread((dir / "s.png").string());
  EXPECT_EQ(png.cols, 640);
  EXPECT_EQ(png.rows, 240);
  std::ifstream in(dir / "s.json");
  const auto info = nlohmann::json::parse(in);
  ASSERT_EQ(info["cameras"].size(), 2u);
  // fx at zoom 2: twice the wide focal length (120 / tan(17 deg)).
  EXPECT_NEAR(info["cameras"][0]["fx"].get<double>(), 2.0 * 120.0 / std::tan(17.0 * M_PI / 180.0),
              1e-6);
  // The left camera sits 3.25 cm left of the report origin (report x is to the right).
  EXPECT_NEAR(info["cameras"][0]["position_report_cm"][0].get<double>(), -3.25, 1e-6);
  fs::remove_all(dir);
}

TEST(Cli, AudioSimWritesFourChannelsAndTheGeometry) {
  const fs::path dir = tempDir();
  const auto r =
      runAvsa("audio-sim " + kScene + " --source violin:violin@80/0.1-0.4 --seconds 0.5 --out " +
              (dir / "a.wav").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto block = avsa::robot::readAudioWav(dir / "a.wav");
  EXPECT_EQ(block.frames(), 24000u);
  std::ifstream in(dir / "a.json");
  const auto info = nlohmann::json::parse(in);
  const auto& mics = info["microphones"];
  const double spacing = std::abs(mics["mic_ext_left"]["report_cm"][0].get<double>() -
                                  mics["mic_ext_right"]["report_cm"][0].get<double>());
  EXPECT_NEAR(spacing, 18.0, 1e-9);  // b = 0.18 m
  EXPECT_EQ(info["sources"][0]["body"], "violin");
  // The violin plays from 0.1 s: before it only the -60 dBFS self-noise is there.
  double before = 0.0;
  double during = 0.0;
  for (std::size_t i = 0; i < 4000; ++i)
    before = std::max(before, std::abs(double(block.channels[0][i])));
  for (std::size_t i = 9600; i < 14400; ++i)
    during = std::max(during, std::abs(double(block.channels[0][i])));
  EXPECT_LT(before, 0.01);
  EXPECT_GT(during, 0.05);
  fs::remove_all(dir);
}

TEST(Cli, VisionFindsTheCornersOfASquareAndWritesThemAsJson) {
  const fs::path dir = tempDir();
  cv::Mat img(160, 200, CV_8UC3, cv::Scalar(200, 200, 200));
  cv::rectangle(img, cv::Point(60, 40), cv::Point(129, 109), cv::Scalar(30, 30, 30), cv::FILLED);
  cv::imwrite((dir / "sq.png").string(), img);
  const auto r = runAvsa("vision " + (dir / "sq.png").string() + " --json " +
                         (dir / "c.json").string() + " --dump " + (dir / "maps").string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(dir / "c.json");
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j["corners"].size(), 4u);
  // The square's corners are at the pixel boundaries 59.5 / 129.5 and 39.5 / 109.5.
  for (const auto& c : j["corners"]) {
    const double x = c["x"].get<double>();
    const double y = c["y"].get<double>();
    EXPECT_LT(std::min(std::abs(x - 59.5), std::abs(x - 129.5)), 2.0);
    EXPECT_LT(std::min(std::abs(y - 39.5), std::abs(y - 109.5)), 2.0);
  }
  EXPECT_TRUE(fs::exists(dir / "maps" / "corners.png"));
  EXPECT_TRUE(fs::exists(dir / "maps" / "e_avg.png"));
  fs::remove_all(dir);
}

// A photograph (Debian's matplotlib-data ships grace_hopper.jpg), at 640 x 480: the stages'
// outputs stay within what the image can hold and the work bound is not reached (it took
// 429 s when graph extraction was quadratic; the test bounds sizes, never the time).
TEST(Cli, VisionOnAPhotographGivesABoundedGraph) {
  const fs::path photo = "/usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg";
  ASSERT_TRUE(fs::exists(photo)) << "tools/setup.sh installs python-matplotlib-data";
  const fs::path dir = tempDir();
  cv::Mat img = cv::imread(photo.string());
  cv::resize(img, img, cv::Size(640, 480), 0, 0, cv::INTER_AREA);
  cv::imwrite((dir / "photo.png").string(), img);
  const auto r =
      runAvsa("vision " + (dir / "photo.png").string() + " --json " + (dir / "v.json").string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(dir / "v.json");
  const auto j = nlohmann::json::parse(in);
  const auto& g = j["graph"];
  const int corners = static_cast<int>(j["corners"].size());
  std::printf(
      "photograph 640x480: %d corners, graph %d vertices (%d corners, %d edge maxima), %d "
      "contours, %d polygons\n",
      corners, g["vertices"].get<int>(), g["corners"].get<int>(), g["edge_maxima"].get<int>(),
      g["contours"].get<int>(), g["polygons"].get<int>());
  // A textured photograph has corners (the face, the uniform's insignia), far fewer than one
  // per 100 pixels.
  EXPECT_GT(corners, 50);
  EXPECT_LT(corners, 640 * 480 / 100);
  EXPECT_EQ(g["dropped_vertices"].get<int>(), 0);
  EXPECT_FALSE(g["steps_exhausted"].get<bool>());
  // Graph vertices are corners, edge maxima and free contour ends: at most two per contour
  // beyond the corners and maxima, and no more corners than the cell model found.
  EXPECT_LE(g["corners"].get<int>(), corners);
  EXPECT_LE(g["vertices"].get<int>(),
            g["corners"].get<int>() + g["edge_maxima"].get<int>() + 2 * g["contours"].get<int>());
  EXPECT_GE(g["contours"].get<int>(), g["vertices"].get<int>() / 2);
  EXPECT_LT(g["vertices"].get<int>(), 4000);
  fs::remove_all(dir);
}

TEST(Cli, AudioFindsTheViolinsPitchAndDirectionInAnAudioSimRecording) {
  const fs::path dir = tempDir();
  const std::string wav = (dir / "v.wav").string();
  ASSERT_EQ(runAvsa("audio-sim " + kScene +
                    " --source violin:violin@80/0.1-0.6 --seconds 0.8 --out " + wav)
                .status,
            0);
  const auto r =
      runAvsa("audio " + wav + " --motor-log " + (dir / "v.motors.jsonl").string() + " --json " +
              (dir / "a.json").string() + " --plots " + (dir / "plots").string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(dir / "a.json");
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j["pitches"].size(), 1u);
  EXPECT_NEAR(j["pitches"][0]["f0_hz"].get<double>(), 262.0, 1.0);
  // The violin stands at (27, -38, 183) cm from the camera midpoint, 10 cm in front of the
  // head centre: azimuth atan(27 / 193) = 8.0 degrees to the right.
  EXPECT_NEAR(j["pitches"][0]["h_alpha_deg"].get<double>(), 8.0, 3.0);
  EXPECT_EQ(j["events"].size(), 2u);
  EXPECT_TRUE(fs::exists(dir / "plots" / "spectrogram.png"));
  fs::remove_all(dir);
}

TEST(Cli, ShapeLearnThenVisionRecognisesTheLearnedShapeElsewhere) {
  const fs::path dir = tempDir();
  const auto draw = [](const std::vector<std::vector<cv::Point>>& polys) {
    cv::Mat img(240, 320, CV_8UC3, cv::Scalar(190, 190, 190));
    cv::fillPoly(img, polys, cv::Scalar(30, 30, 30), cv::LINE_AA);
    return img;
  };
  cv::imwrite((dir / "clean.png").string(), draw({{{160, 60}, {215, 155}, {105, 155}}}));
  fs::create_directories(dir / "models");
  const auto learn = runAvsa("shape learn " + (dir / "clean.png").string() +
                             " --name flute --out " + (dir / "models" / "flute.yaml").string());
  ASSERT_EQ(learn.status, 0) << learn.output;
  EXPECT_THAT(learn.output, HasSubstr("3 vertices, 3 edges"));
  // Elsewhere, rotated and smaller, beside a square.
  cv::imwrite((dir / "scene.png").string(), draw({{{60, 140}, {120, 110}, {118, 177}},
                                                  {{200, 60}, {280, 60}, {280, 140}, {200, 140}}}));
  const auto r = runAvsa("vision " + (dir / "scene.png").string() + " --models " +
                         (dir / "models").string() + " --json " + (dir / "v.json").string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(dir / "v.json");
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j["matches"].size(), 1u);
  EXPECT_EQ(j["matches"][0]["model"], "flute");
  for (const auto& c : j["matches"][0]["corners"])
    EXPECT_LT(c[0].get<double>(), 150.0);  // the triangle, not the square
  fs::remove_all(dir);
}

TEST(Cli, BadInputGivesOneClearLineAndANonZeroExit) {
  const fs::path dir = tempDir();
  const std::string out = " --out " + (dir / "x.png").string();
  struct Case {
    std::string args;
    std::string message;
  };
  const Case cases[] = {
      {"render /nonexistent.xml --stereo" + out, "/nonexistent.xml: model file not found"},
      {"render " + kScene + " --camera middle" + out, "no camera named 'middle'"},
      {"render " + kScene + " --stereo --size 64" + out, "--size '64'"},
      {"render " + kScene + " --stereo --joint elbow=3" + out, "no joint named 'elbow'"},
      {"render " + kScene + " --stereo --joint body_yaw=left" + out, "expected NAME=NUMBER"},
      {"render " + kScene + out, "give --camera NAME or --stereo"},
      {"audio-sim " + kScene + " --source cello:violin" + out, "no body named 'cello'"},
      {"audio-sim " + kScene + " --source violin:guitar" + out, "unknown KIND 'guitar'"},
      {"audio-sim " + kScene + " --source violin:violin --head cube" + out, "--head 'cube'"},
      {"vision /nonexistent.png", "/nonexistent.png: cannot read the image"},
      {"audio /nonexistent.wav", "/nonexistent.wav: cannot read the sound file"},
      {"vision " + std::string(AVSA_MODELS_DIR) + "/../README.md --models /nonexistent",
       "cannot read the image"},
  };
  // A silent four-channel file is valid input: no sounds, exit 0.
  {
    avsa::robot::AudioBlock silent;
    for (auto& ch : silent.channels) ch.assign(4800, 0.0f);
    avsa::robot::writeAudioWavAtomically(dir / "silent.wav", silent);
    const auto r = runAvsa("audio " + (dir / "silent.wav").string());
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_THAT(r.output, HasSubstr("0 sounds"));
  }
  for (const auto& c : cases) {
    SCOPED_TRACE(c.args);
    const auto r = runAvsa(c.args);
    EXPECT_NE(r.status, 0);
    EXPECT_THAT(r.output, HasSubstr(c.message));
  }
  EXPECT_FALSE(fs::exists(dir / "x.png"));  // nothing written on failure
  fs::remove_all(dir);
}

TEST(Cli, VisionStereoTriangulatesTheRenderedViolinAtItsTruePosition) {
  const fs::path dir = tempDir();
  const std::string pose = " --size 640x480 --joint body_yaw=-8 --joint neck_tilt=-11";
  ASSERT_EQ(runAvsa("render " + kScene + " --stereo" + pose + " --out " +
                    (dir / "st.png").string() + " --info " + (dir / "st.json").string())
                .status,
            0);
  for (const std::string cam : {"left", "right"}) {
    ASSERT_EQ(runAvsa("render " + kScene + " --camera " + cam + pose + " --out " +
                      (dir / (cam + ".png")).string())
                  .status,
              0);
  }
  const auto r = runAvsa("vision --stereo " + (dir / "left.png").string() + " " +
                         (dir / "right.png").string() + " --cameras " + (dir / "st.json").string() +
                         " --json " + (dir / "stereo.json").string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream f(dir / "stereo.json");
  const auto j = nlohmann::json::parse(f);
  ASSERT_EQ(j["objects"].size(), 1u);
  const auto& o = j["objects"][0];
  ASSERT_TRUE(o["has_depth"].get<bool>());
  // The plate's front face: the violin's centre (27, -38, 183) cm in the report frame, 0.5 cm
  // nearer. Depth within 2 % and lateral within 1 cm (1.9 m away).
  const auto c = o["centre_report_cm"];
  EXPECT_NEAR(c[2].get<double>(), 182.5, 0.02 * 182.5);
  EXPECT_NEAR(c[0].get<double>(), 27.0, 1.0);
  EXPECT_NEAR(c[1].get<double>(), -38.0, 1.0);
  // Without the cameras' file: a clear error.
  const auto bad = runAvsa("vision --stereo " + (dir / "left.png").string() + " " +
                           (dir / "right.png").string());
  EXPECT_EQ(bad.status, 1);
  EXPECT_THAT(bad.output, HasSubstr("--cameras FILE.json"));
  fs::remove_all(dir);
}

}  // namespace

namespace {

TEST(Cli, TheImageSizesItAcceptsAreTheOnesThatRunAndSmallOnesAreWarned) {
  const std::string scenario = AVSA_MODELS_DIR "/../scenarios/flute_violin.yaml";
  const auto out = (tempDir() / "sizes").string();
  // Below the cell model's filters: refused before anything runs, naming the range.
  const auto tiny = runAvsa("run " + scenario + " --out " + out + " --size 16x16 --no-video");
  EXPECT_EQ(tiny.status, 1) << tiny.output;
  EXPECT_THAT(tiny.output, HasSubstr("--size '16x16': expected WIDTHxHEIGHT, 32 to 4096 each"));
  EXPECT_FALSE(fs::exists(out));
  // The smallest accepted size runs (a result, 0 or 2), and is warned: the foci need 176x132.
  const auto smallest =
      runAvsa("run " + scenario + " --out " + out + " --size 32x32 --until-key 0 --no-video");
  EXPECT_TRUE(smallest.status == 0 || smallest.status == 2) << smallest.output;
  EXPECT_THAT(smallest.output, HasSubstr("the perception may not hold at 32x32: below 176x132"));
  EXPECT_TRUE(fs::exists(fs::path(out) / "summary.json"));
  const auto enough =
      runAvsa("run " + scenario + " --out " + out + " --size 176x132 --until-key 0 --no-video");
  EXPECT_TRUE(enough.status == 0 || enough.status == 2) << enough.output;
  EXPECT_THAT(enough.output, testing::Not(HasSubstr("may not hold")));
  // --help states the range that runs.
  EXPECT_THAT(runAvsa("run --help").output, HasSubstr("32 to 4096 each"));
  fs::remove_all(out);
}

}  // namespace
