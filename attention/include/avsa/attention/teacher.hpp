#pragma once
// Learning by asking (Sect. 8.3): what the robot cannot evaluate is put to a teacher, who
// names it or declines.
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "avsa/robot/types.hpp"

namespace avsa::attention {

/// Something the robot cannot evaluate, put to the teacher.
struct Question {
  enum class Kind { kSound, kShape };
  Kind kind = Kind::kSound;
  robot::Timestamp t = 0.0;
  std::string text;
  double f0_hz = 0.0;
  int corners = 0;
  cv::Mat crop;
  std::vector<cv::Point2d> polygon;  ///< kShape: the cluster's corners in the image, in order
};

/// How well a seen polygon fits a shape (docs/attention.md, "The teacher by shape"): over every
/// cyclic pairing of the corners, both ways round (a reflection too), the largest difference of
/// interior angles and the largest ratio of side lengths (each as a share of the perimeter).
/// Empty for another number of corners.
struct ShapeFit {
  double max_angle_diff_deg = 0.0;
  double max_side_ratio = 1.0;
  [[nodiscard]] double cost() const;
};
std::optional<ShapeFit> fitShape(const std::vector<cv::Point2d>& seen,
                                 const std::vector<cv::Point2d>& shape);

class Teacher {
 public:
  virtual ~Teacher() = default;
  /// The object's name, or nothing if the teacher declines.
  virtual std::optional<std::string> ask(const Question& q) = 0;
};

/// Answers given in advance (the scenario file): for sounds by frequency, for shapes by a shape
/// (the closest within the tolerances: interior angles within kShapeAngleDeg, side shares within
/// a ratio of kShapeSideRatio) or else by corner count.
class ScriptedTeacher final : public Teacher {
 public:
  struct Answer {
    Question::Kind kind = Question::Kind::kSound;
    double f0_hz = 0.0;  ///< sounds: matches within 3 %
    int corners = 0;     ///< shapes: matches this corner count
    std::string name;
    std::vector<cv::Point2d> shape;  ///< shapes: matches this polygon (x right, y up), if given
  };
  static constexpr double kShapeAngleDeg = 20.0;
  static constexpr double kShapeSideRatio = 1.6;
  explicit ScriptedTeacher(std::vector<Answer> answers) : answers_(std::move(answers)) {}
  std::optional<std::string> ask(const Question& q) override;
  [[nodiscard]] int questionsAsked() const { return asked_; }

 private:
  std::vector<Answer> answers_;
  int asked_ = 0;
};

/// Asks a person on a terminal; the cluster's crop is saved as a PNG for them to look at.
class InteractiveTeacher final : public Teacher {
 public:
  InteractiveTeacher(std::istream& in, std::ostream& out, std::filesystem::path crop_dir)
      : in_(in), out_(out), crop_dir_(std::move(crop_dir)) {}
  std::optional<std::string> ask(const Question& q) override;

 private:
  std::istream& in_;
  std::ostream& out_;
  std::filesystem::path crop_dir_;
  int count_ = 0;
};

/// Never answers: unknown things stay unknown.
class DecliningTeacher final : public Teacher {
 public:
  std::optional<std::string> ask(const Question&) override { return std::nullopt; }
};

}  // namespace avsa::attention
