// Teachers (Sect. 8.3): answers given in advance, or a person on a terminal.
#include "avsa/attention/teacher.hpp"

#include <istream>
#include <ostream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace avsa::attention {

std::optional<std::string> ScriptedTeacher::ask(const Question& q) {
  ++asked_;
  for (const auto& a : answers_) {
    if (a.kind != q.kind) continue;
    if (q.kind == Question::Kind::kSound && std::abs(q.f0_hz - a.f0_hz) <= 0.03 * a.f0_hz)
      return a.name;
    if (q.kind == Question::Kind::kShape && q.corners == a.corners) return a.name;
  }
  return std::nullopt;
}

std::optional<std::string> InteractiveTeacher::ask(const Question& q) {
  std::string where;
  if (!q.crop.empty()) {
    std::filesystem::create_directories(crop_dir_);
    const auto path = crop_dir_ / ("question_" + std::to_string(++count_) + ".png");
    cv::Mat bgr;
    cv::cvtColor(q.crop, bgr, cv::COLOR_RGB2BGR);
    if (cv::imwrite(path.string(), bgr)) where = " (see " + path.string() + ")";
  }
  out_ << "[teacher] t = " << q.t << " s: " << q.text << where << "\n"
       << "[teacher] what is it? (a name, or an empty line to decline) " << std::flush;
  std::string line;
  if (!std::getline(in_, line)) return std::nullopt;
  line.erase(0, line.find_first_not_of(" \t"));
  line.erase(line.find_last_not_of(" \t\r") + 1);
  if (line.empty()) return std::nullopt;
  return line;
}

}  // namespace avsa::attention
