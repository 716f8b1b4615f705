#pragma once

// Progress of a search: done and failed of the total, jobs/s over the last kRateWindow, ETA and
// live workers, as a bar redrawn in place on a terminal or as a log line every few seconds.

#include <chrono>
#include <cstdint>
#include <deque>
#include <iosfwd>
#include <string>
#include <utility>

namespace swarmgrid::coordinator {

inline constexpr std::chrono::seconds kRateWindow{20};
inline constexpr std::chrono::milliseconds kBarRedraw{200};

struct ProgressState {
  int64_t total = 0, done = 0, failed = 0;
  int workers = 0, threads = 0;
};

class Progress {
 public:
  using Clock = std::chrono::steady_clock;
  Progress(std::ostream& out, bool bar, std::chrono::milliseconds line_every);

  // Records a sample and, when it is time, draws the bar or prints a line.
  void tick(const ProgressState& state, bool force = false);
  // Prints a log line without garbling the bar (the bar is redrawn on the next tick).
  void log(const std::string& line);
  // Clears the bar before the summary.
  void finish();
  // Results per second over the last kRateWindow (0 until there are two samples).
  double rate() const;
  // "3m 05s", "1h 02m", "?" when unknown.

 private:
  std::string text(const ProgressState& state) const;

  std::ostream& out_;
  bool bar_;
  std::chrono::milliseconds every_;
  Clock::time_point last_draw_{};
  bool drawn_ = false;
  std::deque<std::pair<Clock::time_point, int64_t>> samples_;  // (time, done)
};

}  // namespace swarmgrid::coordinator
