#pragma once
// The drivers' time base: seconds on the steady clock (capture times, overrun spans).
#include <chrono>

namespace avsa::drivers {

inline double steadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace avsa::drivers
