#include "avsa/common/interrupt.hpp"

#include <signal.h>

#include <csignal>
#include <mutex>

namespace avsa {
namespace {

// The one piece of process state a signal handler may touch: the signal that came, or 0.
volatile std::sig_atomic_t g_signal = 0;

extern "C" void onStopSignal(int sig) {
  g_signal = sig;
}

// Scopes nest and may overlap in threads (two runs of the Python module at once): the first
// installs the handlers and the last restores what was there before, so that overlapping
// scopes never leave this handler in place of the program's own.
struct HandlerState {
  std::mutex mutex;
  int depth = 0;
  struct sigaction old_int {};
  struct sigaction old_term {};
};
HandlerState& handlerState() {
  static HandlerState s;
  return s;
}

}  // namespace

InterruptScope::InterruptScope() {
  HandlerState& h = handlerState();
  const std::lock_guard lock(h.mutex);
  if (h.depth++ > 0) return;
  g_signal = 0;
  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  ::sigaction(SIGINT, &sa, &h.old_int);
  ::sigaction(SIGTERM, &sa, &h.old_term);
}

InterruptScope::~InterruptScope() {
  HandlerState& h = handlerState();
  const std::lock_guard lock(h.mutex);
  if (--h.depth > 0) return;
  ::sigaction(SIGINT, &h.old_int, nullptr);
  ::sigaction(SIGTERM, &h.old_term, nullptr);
}

void checkInterrupt() {
  if (const int sig = g_signal; sig != 0) throw Interrupted(sig);
}

int pendingInterrupt() {
  return g_signal;
}

void checkInterrupt(const std::string& during) {
  if (const int sig = g_signal; sig != 0) throw Interrupted(sig, during);
}

}  // namespace avsa
