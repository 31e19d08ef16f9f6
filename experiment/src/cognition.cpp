#include "cognition.hpp"

namespace avsa::experiment {

ScenarioTeacher::ScenarioTeacher(const sim::Scenario& scenario, QuestionLog log)
    : answers_(teacherAnswers(scenario)), log_(std::move(log)) {}

std::optional<std::string> ScenarioTeacher::ask(const attention::Question& q) {
  auto a = answers_.ask(q);
  if (log_) log_(q, a);
  return a;
}

Cognition::Cognition(const sim::Scenario& scenario, robot::RobotIO& io,
                     const attention::LoopParameters& params, attention::LoopObserver* observer,
                     QuestionLog questions, std::filesystem::path knowledge_file)
    : teacher_(scenario, std::move(questions)),
      attention_(scenario.knowledge.empty() ? attention::KnowledgeBase()
                                            : attention::KnowledgeBase::load(scenario.knowledge),
                 teacher_, recognizer_, {}, std::move(knowledge_file)),
      loop_(io, attention_, attention::GazeController(), params, observer) {}

std::optional<std::string> Cognition::focus() const {
  const auto& m = attention_.map();
  if (!m.focus_key) return std::nullopt;
  return m.byKey(*m.focus_key)->name;
}

}  // namespace avsa::experiment
