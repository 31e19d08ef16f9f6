#pragma once
// SIGINT and SIGTERM turned into an orderly stop: while an InterruptScope lives, the signals
// only set a flag, and long work (a run's loop, a sweep's planning, sound synthesis) polls
// checkInterrupt() to stop where it can clean up (a staging directory, a temporary file).
#include <stdexcept>
#include <string>

namespace avsa {

/// Thrown by checkInterrupt() after SIGINT or SIGTERM; main() exits with 128 + signal.
/// `during` says what was stopped ("speech synthesis for source 'talker'"), when known.
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(int sig, std::string what_stopped = {})
      : std::runtime_error("interrupted"), signal(sig), during(std::move(what_stopped)) {}
  int signal;
  std::string during;
};

/// While it lives, SIGINT and SIGTERM only set a flag that checkInterrupt() turns into
/// Interrupted, so that a run can remove its staging directory before it exits. Scopes may nest
/// and overlap in threads: the outermost restores the handlers that were there before.
class InterruptScope {
 public:
  InterruptScope();
  ~InterruptScope();
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;
};
/// Throws Interrupted when a signal came since the scope began.
void checkInterrupt();
/// The same, saying what it stopped ("speech synthesis (source 'talker')").
void checkInterrupt(const std::string& during);
/// The signal that came since the scope began, or 0 (for waits that end on one, not throw).
[[nodiscard]] int pendingInterrupt();

}  // namespace avsa
