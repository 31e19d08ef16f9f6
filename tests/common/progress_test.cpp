// The progress line: the amounts, the percentage, the time left at the rate so far, and when it
// prints, all on an injected clock (no test waits for real time).
#include "avsa/common/progress.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <string>

namespace {

using avsa::ProgressLine;
using testing::HasSubstr;

/// A FILE* whose content the test reads back.
class MemoryStream {
 public:
  MemoryStream() : file_(open_memstream(&data_, &size_)) {}
  ~MemoryStream() {
    std::fclose(file_);
    std::free(data_);
  }
  MemoryStream(const MemoryStream&) = delete;
  MemoryStream& operator=(const MemoryStream&) = delete;
  std::FILE* file() { return file_; }
  std::string text() {
    std::fflush(file_);
    return std::string(data_, size_);
  }

 private:
  char* data_ = nullptr;
  std::size_t size_ = 0;
  std::FILE* file_;
};

TEST(ProgressLine, SaysHowFarOfHowMuchAndTheTimeLeftAtTheRateSoFar) {
  double now = 100.0;
  MemoryStream out;
  ProgressLine p("avsa run", "s simulated", out.file(), [&] { return now; });
  now = 110.0;  // 10 s for 4 of 20: 16 more at 2.5 s each is 40 s
  EXPECT_EQ(p.text(4.0, 20.0, "events 3"),
            "avsa run: 4 of 20 s simulated (20 %), 10 s elapsed, about 40 s left, events 3");
  p.setTotalIsBound(true);
  EXPECT_EQ(
      p.text(2.5, 10.0, ""),
      "avsa run: 2.5 of at most 10.0 s simulated (25 %), 10 s elapsed, at most about 30 s left");
  // Done, or an unknown total: nothing left to estimate.
  EXPECT_EQ(p.text(20.0, 20.0, ""), "avsa run: 20 of at most 20 s simulated (100 %), 10 s elapsed");
  EXPECT_EQ(p.text(7.0, 0.0, ""), "avsa run: 7 s simulated, 10 s elapsed");
  now = 100.0 + 3725.0;
  EXPECT_THAT(p.text(1.0, 2.0, ""), HasSubstr("1 h 03 min elapsed, at most about 1 h 03 min left"));
}

TEST(ProgressLine, InALogPrintsALineEveryIntervalAndOnATerminalRewritesItInPlace) {
  double now = 0.0;
  MemoryStream log;
  ProgressLine p(
      "avsa sweep plan", "jobs", log.file(), [&] { return now; }, 10.0);
  p.setTerminal(false);
  p.update(1, 100);  // at the start: nothing yet (short work prints nothing)
  EXPECT_EQ(log.text(), "");
  now = 9.9;
  EXPECT_FALSE(p.due());
  p.update(50, 100);
  EXPECT_EQ(log.text(), "");
  now = 10.0;
  EXPECT_TRUE(p.due());
  p.update(50, 100);
  EXPECT_EQ(log.text(), "avsa sweep plan: 50 of 100 jobs (50 %), 10 s elapsed, about 10 s left\n");
  now = 15.0;
  p.update(75, 100);  // 5 s later: not yet
  p.set(100, 100);
  p.finish();  // a line was printed before: the last state follows
  EXPECT_EQ(log.text(),
            "avsa sweep plan: 50 of 100 jobs (50 %), 10 s elapsed, about 10 s left\n"
            "avsa sweep plan: 100 of 100 jobs (100 %), 15 s elapsed\n");

  MemoryStream term;
  now = 0.0;
  ProgressLine t("avsa audio", "s of audio", term.file(), [&] { return now; });
  t.setTerminal(true);
  now = 0.5;  // every 0.5 s on a terminal, the line rewritten and erased to its end
  t.update(30, 60);
  now = 0.7;
  t.update(31, 60);
  now = 1.0;
  t.update(60, 60);
  t.finish();
  EXPECT_EQ(term.text(),
            "\ravsa audio: 30 of 60 s of audio (50 %), 1 s elapsed, about 1 s left\x1b[K"
            "\ravsa audio: 60 of 60 s of audio (100 %), 1 s elapsed\x1b[K"
            "\ravsa audio: 60 of 60 s of audio (100 %), 1 s elapsed\x1b[K\n");
}

TEST(ProgressLine, ShortWorkInALogPrintsNothingAtAll) {
  double now = 0.0;
  MemoryStream log;
  ProgressLine p("avsa audio-sim", "s simulated", log.file(), [&] { return now; });
  p.setTerminal(false);
  now = 2.0;
  p.update(3, 3);
  p.finish();
  EXPECT_EQ(log.text(), "");
  EXPECT_EQ(avsa::formatDuration(59.2), "60 s");
  EXPECT_EQ(avsa::formatDuration(61.0), "1 min 01 s");
}

}  // namespace
