#include "avsa/common/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace avsa {

std::string formatDuration(double seconds) {
  char b[64];
  if (!(seconds >= 0.0) || !std::isfinite(seconds)) return "?";
  if (seconds < 60.0) {
    std::snprintf(b, sizeof(b), "%.0f s", std::ceil(seconds));
  } else if (seconds < 3600.0) {
    const auto s = static_cast<long>(std::ceil(seconds));
    std::snprintf(b, sizeof(b), "%ld min %02ld s", s / 60, s % 60);
  } else {
    const auto m = static_cast<long>(std::ceil(seconds / 60.0));
    std::snprintf(b, sizeof(b), "%ld h %02ld min", m / 60, m % 60);
  }
  return b;
}

ProgressLine::ProgressLine(std::string label, std::string unit, std::FILE* out, Clock clock,
                           double log_interval_s)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      out_(out),
      clock_(clock ? std::move(clock) : Clock([] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
            .count();
      })),
      interval_s_(log_interval_s),
      terminal_(out != nullptr && ::isatty(::fileno(out)) != 0) {
  start_ = clock_();
  last_print_ = start_;  // nothing for work that ends before the first interval
}

std::string ProgressLine::text(double done, double total, const std::string& extra) const {
  const double elapsed = clock_() - start_;
  char b[256];
  std::string line = label_ + ": ";
  const bool integral = done == std::floor(done) && total == std::floor(total);
  if (total > 0.0) {
    std::snprintf(
        b, sizeof(b), integral ? "%.0f of %s%.0f %s (%.0f %%)" : "%.1f of %s%.1f %s (%.0f %%)",
        done, bound_ ? "at most " : "", total, unit_.c_str(), 100.0 * std::min(1.0, done / total));
  } else {
    std::snprintf(b, sizeof(b), integral ? "%.0f %s" : "%.1f %s", done, unit_.c_str());
  }
  line += b;
  line += ", " + formatDuration(elapsed) + " elapsed";
  // The rate so far; nothing to say before the first amount.
  if (total > 0.0 && done > 0.0 && done < total)
    line += std::string(bound_ ? ", at most about " : ", about ") +
            formatDuration(elapsed * (total - done) / done) + " left";
  if (!extra.empty()) line += ", " + extra;
  return line;
}

bool ProgressLine::due() const {
  return out_ != nullptr && clock_() - last_print_ >= (terminal_ ? 0.5 : interval_s_);
}

void ProgressLine::update(double done, double total, const std::string& extra) {
  set(done, total, extra);
  if (!due()) return;
  last_print_ = clock_();
  const auto line = text(done, total, extra);
  if (terminal_) {
    std::fprintf(out_, "\r%s\x1b[K", line.c_str());  // erase what a longer line left
  } else {
    std::fprintf(out_, "%s\n", line.c_str());
  }
  std::fflush(out_);
  printed_ = true;
}

void ProgressLine::finish() {
  if (out_ == nullptr) return;
  const auto line = text(done_, total_, extra_);
  if (terminal_) {
    std::fprintf(out_, "\r%s\x1b[K\n", line.c_str());
  } else if (printed_) {
    std::fprintf(out_, "%s\n", line.c_str());
  }
  std::fflush(out_);
}

}  // namespace avsa
