#include "avsa/common/fftw.hpp"

namespace avsa::fftw {

std::mutex& plannerMutex() {
  static std::once_flag once;
  std::call_once(once, [] { fftwf_make_planner_thread_safe(); });
  static std::mutex m;  // FFTW's planner is process-wide state: so is its lock
  return m;
}

}  // namespace avsa::fftw
