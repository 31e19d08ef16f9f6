#pragma once
// The robot's cognition for a scenario, built the same way for every backend and for the
// environment: the knowledge base, the teacher, the shape recogniser, the selective attention and
// the loop (docs/loop.md, "One tick").
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "avsa/attention/knowledge.hpp"
#include "avsa/attention/loop.hpp"
#include "avsa/experiment/run.hpp"
#include "avsa/sim/scenario.hpp"

namespace avsa::experiment {

/// A teacher's questions and answers, as they happen.
using QuestionLog =
    std::function<void(const attention::Question&, const std::optional<std::string>& answer)>;

/// The scenario's teacher (its answers given in advance), with every question and answer passed
/// to `log` when there is one.
class ScenarioTeacher final : public attention::Teacher {
 public:
  ScenarioTeacher(const sim::Scenario& scenario, QuestionLog log);
  std::optional<std::string> ask(const attention::Question& q) override;

 private:
  attention::ScriptedTeacher answers_;
  QuestionLog log_;
};

/// Knowledge (the scenario's file, or none), teacher, recogniser, attention and the loop on
/// `io`. `knowledge_file`: where learned knowledge is persisted (empty: nowhere).
class Cognition {
 public:
  Cognition(const sim::Scenario& scenario, robot::RobotIO& io,
            const attention::LoopParameters& params, attention::LoopObserver* observer,
            QuestionLog questions = {}, std::filesystem::path knowledge_file = {});
  Cognition(const Cognition&) = delete;
  Cognition& operator=(const Cognition&) = delete;

  [[nodiscard]] attention::SelectiveAttention& attention() { return attention_; }
  [[nodiscard]] const attention::SelectiveAttention& attention() const { return attention_; }
  [[nodiscard]] attention::AttentionLoop& loop() { return loop_; }
  [[nodiscard]] const attention::AttentionLoop& loop() const { return loop_; }
  /// The name of the focus of attention now, if any.
  [[nodiscard]] std::optional<std::string> focus() const;

 private:
  ScenarioTeacher teacher_;
  attention::GraphShapeRecognizer recognizer_;
  attention::SelectiveAttention attention_;
  attention::AttentionLoop loop_;
};

}  // namespace avsa::experiment
