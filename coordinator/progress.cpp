#include "coordinator/progress.h"

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <ostream>
#include <sstream>

#include "common/text.h"

namespace swarmgrid::coordinator {

Progress::Progress(std::ostream& out, bool bar, std::chrono::milliseconds line_every)
    : out_(out), bar_(bar), every_(bar ? kBarRedraw : line_every) {}

double Progress::rate() const {
  if (samples_.size() < 2) return 0;
  const double dt =
      std::chrono::duration<double>(samples_.back().first - samples_.front().first).count();
  if (dt <= 0) return 0;
  return static_cast<double>(samples_.back().second - samples_.front().second) / dt;
}

std::string Progress::text(const ProgressState& st) const {
  const double r = rate();
  const int64_t remaining = st.total - st.done - st.failed;
  const double fraction =
      st.total > 0 ? static_cast<double>(st.done + st.failed) / static_cast<double>(st.total) : 1;
  std::ostringstream line;
  if (bar_) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(fraction * kWidth);
    line << '[' << std::string(static_cast<size_t>(filled), '#')
         << std::string(static_cast<size_t>(kWidth - filled), '.') << "] ";
  }
  // A failed job is finished but not done: the two are counted apart, and the percentage says
  // how much is finished either way.
  line << st.done << " done, " << st.failed << " failed of " << st.total << " (" << std::fixed
       << std::setprecision(1) << 100.0 * fraction << "% finished), " << std::setprecision(1) << r
       << " jobs/s, ETA "
       << (remaining == 0 ? std::string("0s")
           : r > 0        ? duration_text(static_cast<double>(remaining) / r)
                          : "?")
       << ", " << count_text(st.workers, "worker", "workers") << " ("
       << count_text(st.threads, "thread", "threads") << ")";
  return line.str();
}

void Progress::tick(const ProgressState& state, bool force) {
  const auto now = Clock::now();
  if (samples_.empty() || now - samples_.back().first >= std::chrono::milliseconds(250)) {
    samples_.emplace_back(now, state.done);
    while (samples_.size() > 2 && now - samples_.front().first > kRateWindow) samples_.pop_front();
  }
  if (!force && now - last_draw_ < every_) return;
  last_draw_ = now;
  if (bar_) {
    out_ << "\r\033[K" << text(state) << std::flush;
    drawn_ = true;
  } else {
    out_ << "coordinator: " << text(state) << std::endl;
    drawn_ = true;
  }
}

void Progress::log(const std::string& line) {
  if (bar_ && drawn_) out_ << "\r\033[K";
  out_ << line << std::endl;
  if (bar_) {
    drawn_ = false;
    last_draw_ = {};  // redraw at the next tick
  }
}

void Progress::finish() {
  if (bar_ && drawn_) out_ << std::endl;  // the final bar stays on screen
  drawn_ = false;
}

}  // namespace swarmgrid::coordinator
