#pragma once
// The progress line of long commands (avsa run, sweep plan and run, audio, audio-sim): how far,
// of how much, and when it will end at the rate so far.
#include <chrono>
#include <cstdio>
#include <functional>
#include <string>

namespace avsa {

class ProgressLine {
 public:
  /// Seconds since some fixed instant; the steady clock unless a test injects another.
  using Clock = std::function<double()>;

  /// `label` starts the line ("avsa run"), `unit` follows the amounts ("s simulated", "jobs").
  /// On a terminal the line is rewritten in place at most every 0.5 s; elsewhere (a log file) a
  /// new line is written at most every `log_interval_s`.
  ProgressLine(std::string label, std::string unit, std::FILE* out = stderr, Clock clock = {},
               double log_interval_s = 10.0);
  /// Forces terminal (true) or log (false) behaviour instead of asking the stream.
  void setTerminal(bool terminal) { terminal_ = terminal; }
  /// The total is an upper bound ("12 of at most 40 s"): the work may end sooner.
  void setTotalIsBound(bool bound) { bound_ = bound; }
  /// Whether update() would print now (to skip building its `extra` text).
  [[nodiscard]] bool due() const;
  /// `done` of `total` (total <= 0: unknown, no percentage or ETA), with `extra` at the end
  /// ("events 12"). Prints when due.
  void update(double done, double total, const std::string& extra = {});
  /// The state, without printing (finish() prints it).
  void set(double done, double total, const std::string& extra = {}) {
    done_ = done;
    total_ = total;
    extra_ = extra;
  }
  /// The last state printed at once (in a log: only when a line was printed before), and the
  /// line ended.
  void finish();
  /// The text of the line for this state now (without \r or \n).
  [[nodiscard]] std::string text(double done, double total, const std::string& extra) const;

 private:
  std::string label_;
  std::string unit_;
  std::FILE* out_;
  Clock clock_;
  double interval_s_;
  bool terminal_;
  bool bound_ = false;
  double start_ = 0.0;
  double last_print_ = 0.0;
  double done_ = 0.0;
  double total_ = 0.0;
  std::string extra_;
  bool printed_ = false;
};

/// "3.4 s", "2 min 05 s", "1 h 02 min": a duration for people.
std::string formatDuration(double seconds);

}  // namespace avsa
