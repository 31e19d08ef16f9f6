// The live view (avsa run --view): under a virtual X display (Xvfb, started and stopped by this
// test by its pid) the window shows exactly the picture the run writes as view.png, and that
// picture has what the view promises (the cameras, the map with the robot where the geometry
// puts it, a spectrogram with sound in it); without a display the run refuses at once.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "run_cli.hpp"

namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;

const std::string kScenario = AVSA_SCENARIOS_DIR "/flute_violin.yaml";

/// An Xvfb server of this test: started with -displayfd (it says its display when ready),
/// stopped by its pid.
class VirtualDisplay {
 public:
  VirtualDisplay() {
    int fds[2];
    if (::pipe(fds) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::close(fds[0]);
      ::dup2(fds[1], 3);
      std::freopen("/dev/null", "w", stderr);
      ::execlp("Xvfb", "Xvfb", "-displayfd", "3", "-screen", "0", "1280x1024x24", "-nolisten",
               "tcp", static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(fds[1]);
    std::string number;
    char c = 0;
    while (::read(fds[0], &c, 1) == 1 && c != '\n') number += c;
    ::close(fds[0]);
    if (!number.empty()) display_ = ":" + number;
  }
  ~VirtualDisplay() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
  }
  VirtualDisplay(const VirtualDisplay&) = delete;
  VirtualDisplay& operator=(const VirtualDisplay&) = delete;
  [[nodiscard]] const std::string& name() const { return display_; }

 private:
  pid_t pid_ = -1;
  std::string display_;
};

/// An X window dump (xwd's XWD format, ZPixmap of 24 or 32 bits a pixel) as an RGB image.
std::optional<cv::Mat> readXwd(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  const std::string d((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (d.size() < 100) return std::nullopt;
  const auto field = [&](int i) {
    const auto* p = reinterpret_cast<const unsigned char*>(d.data()) + 4 * i;
    return std::uint32_t{p[0]} << 24 | std::uint32_t{p[1]} << 16 | std::uint32_t{p[2]} << 8 | p[3];
  };
  const std::uint32_t header = field(0), format = field(2), width = field(4), height = field(5);
  const std::uint32_t byte_order = field(7), bpp = field(11), stride = field(12);
  const std::uint32_t ncolors = field(19);
  if (format != 2 || (bpp != 24 && bpp != 32) || byte_order != 0) return std::nullopt;
  const std::size_t offset = header + 12u * ncolors;
  if (d.size() < offset + static_cast<std::size_t>(stride) * height) return std::nullopt;
  cv::Mat rgb(static_cast<int>(height), static_cast<int>(width), CV_8UC3);
  const std::size_t step = bpp / 8;
  for (std::uint32_t y = 0; y < height; ++y) {
    const auto* row = reinterpret_cast<const unsigned char*>(d.data()) + offset + y * stride;
    for (std::uint32_t x = 0; x < width; ++x) {
      const unsigned char* px = row + x * step;  // little endian: blue, green, red
      rgb.at<cv::Vec3b>(static_cast<int>(y), static_cast<int>(x)) = {px[2], px[1], px[0]};
    }
  }
  return rgb;
}

std::string readAll(const fs::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(LiveView, TheWindowShowsTheViewThatTheRunWritesAndTheViewHasItsParts) {
  if (avsa::test::runCommand("command -v Xvfb && command -v xwd").status != 0)
    GTEST_SKIP() << "Xvfb or xwd is not installed (tools/setup.sh installs xvfb and x11-apps)";
  const VirtualDisplay display;
  ASSERT_FALSE(display.name().empty()) << "Xvfb did not start";
  const fs::path dir = fs::temp_directory_path() / ("avsa_live_view_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path out = dir / "run";
  const fs::path log = dir / "log.txt";
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setenv("DISPLAY", display.name().c_str(), 1);
    std::freopen(log.c_str(), "w", stderr);
    std::freopen("/dev/null", "w", stdout);
    ::execl(AVSA_CLI, AVSA_CLI, "run", kScenario.c_str(), "--out", out.c_str(), "--size", "320x240",
            "--until-key", "2", "--no-video", "--view", "--view-hold", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Wait for the run to end and hold its view (polling: nothing is asserted about time).
  bool holding = false;
  for (int i = 0; i < 60000 && !holding; ++i) {
    holding = readAll(log).find("holding the view") != std::string::npos;
    int status = 0;
    if (!holding && ::waitpid(pid, &status, WNOHANG) == pid) FAIL() << readAll(log);
    if (!holding) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(holding) << readAll(log);
  const fs::path shot = dir / "screen.xwd";
  const auto view = [&] {
    cv::Mat bgr = cv::imread((out / "view.png").string());
    cv::Mat rgb;
    if (!bgr.empty()) cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    return rgb;
  }();
  ASSERT_FALSE(view.empty()) << "no view.png";
  // The window shows that picture, pixel for pixel, somewhere on the screen (X draws
  // asynchronously: the dump is taken again until it has, or 200 tries).
  double worst = -1.0;  // the largest difference of a pixel channel where it matches best
  cv::Point at;
  for (int attempt = 0; attempt < 200 && worst != 0.0; ++attempt) {
    const auto xwd = avsa::test::runCommand("xwd -root -silent -display " + display.name() +
                                            " -out " + shot.string());
    ASSERT_EQ(xwd.status, 0) << xwd.output;
    const auto screen = readXwd(shot);
    ASSERT_TRUE(screen.has_value()) << "not an XWD dump xwd writes";
    cv::Mat score;  // where it is (in floating point: the exact test follows)
    cv::matchTemplate(*screen, view, score, cv::TM_SQDIFF);
    cv::minMaxLoc(score, nullptr, nullptr, &at, nullptr);
    worst = cv::norm((*screen)(cv::Rect(at, view.size())), view, cv::NORM_INF);
    if (worst != 0.0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(worst, 0.0) << "the best match at " << at.x << ", " << at.y;
  // SIGTERM ends the hold; the run was complete and published: its own status (0 or 2).
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  int raw = 0;
  ASSERT_EQ(::waitpid(pid, &raw, 0), pid);
  ASSERT_TRUE(WIFEXITED(raw));
  EXPECT_TRUE(WEXITSTATUS(raw) == 0 || WEXITSTATUS(raw) == 2) << readAll(log);

  // The layout for 320 x 240: a 28 px header, left | right | map (240 px), a 150 px
  // spectrogram and a 120 px direction strip: 880 x 538.
  EXPECT_EQ(view.cols, 2 * 320 + 240);
  EXPECT_EQ(view.rows, 28 + 240 + 150 + 120);
  // Its parts. The cameras: two different images, each with something in it.
  const cv::Mat left = view(cv::Rect(0, 28, 320, 240));
  const cv::Mat right = view(cv::Rect(320, 28, 320, 240));
  cv::Scalar mean, sd;
  cv::meanStdDev(left, mean, sd);
  EXPECT_GT(sd[0] + sd[1] + sd[2], 10.0);
  EXPECT_GT(cv::norm(left, right, cv::NORM_L1), 1000.0);
  // The map: the robot (a dark grey disc of 8 px, 80 80 80) at the report frame's origin, which
  // the plot puts at x = (0 - (-2)) / 3.5 of its width and z = 0.5 / 3.5 above its bottom; 5 px
  // below its centre (the focus line leaves it upwards, to the objects in front).
  const double scale = 240 / 3.5;
  const cv::Point robot(640 + static_cast<int>(2.0 * scale),
                        28 + 240 - static_cast<int>(0.5 * scale) + 5);
  EXPECT_EQ(view.at<cv::Vec3b>(robot), cv::Vec3b(80, 80, 80));
  // The spectrogram: the violin played up to key 2, so its last seconds are not all dark.
  const cv::Mat spectrogram = view(cv::Rect(0, 28 + 240 + 20, 880, 130));
  cv::Mat grey;
  cv::cvtColor(spectrogram, grey, cv::COLOR_RGB2GRAY);
  EXPECT_GT(cv::countNonZero(grey > 128), 500);
  // Directions were marked: some pixel of the strip is neither background nor grid.
  const cv::Mat directions = view(cv::Rect(0, 28 + 240 + 150 + 20, 880, 100));
  cv::Mat marks;
  cv::inRange(directions, cv::Scalar(0, 0, 0), cv::Scalar(200, 200, 255), marks);
  EXPECT_GT(cv::countNonZero(marks), 20);
  if (std::getenv("AVSA_KEEP_TEST_OUTPUT") == nullptr) fs::remove_all(dir);
}

TEST(LiveView, WithoutADisplayTheRunRefusesAtOnceAndNamesWhy) {
  const fs::path out = fs::temp_directory_path() / ("avsa_no_view_" + std::to_string(::getpid()));
  const std::string run = std::string(AVSA_CLI) + " run " + kScenario + " --out " + out.string() +
                          " --size 320x240 --until-key 0 --no-video --view";
  const auto unset = avsa::test::runCommand("env -u DISPLAY " + run);
  EXPECT_EQ(unset.status, 1) << unset.output;
  EXPECT_THAT(unset.output, HasSubstr("the live view needs an X display and DISPLAY is not set"));
  const auto absent = avsa::test::runCommand("DISPLAY=:987 " + run);
  EXPECT_EQ(absent.status, 1) << absent.output;
  EXPECT_THAT(absent.output, HasSubstr("cannot connect to the X display ':987'"));
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
