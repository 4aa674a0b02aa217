#include "host/cli/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace dtvr {

namespace {

// Redraws at most this often: fast enough to look live, rare enough to cost nothing.
constexpr std::chrono::milliseconds kRedraw{250};

}  // namespace

double seconds_to_go(int done, int total, double elapsed_s) {
  if (done <= 0 || total <= 0) return -1;
  return elapsed_s / done * std::max(0, total - done);
}

std::string format_duration(double seconds) {
  char buf[32];
  if (seconds < 10) {
    std::snprintf(buf, sizeof buf, "%.1f s", seconds);
  } else if (seconds < 60) {
    std::snprintf(buf, sizeof buf, "%.0f s", seconds);
  } else if (seconds < 3600) {
    const long s = std::lround(seconds);
    std::snprintf(buf, sizeof buf, "%ld min %02ld s", s / 60, s % 60);
  } else {
    const long m = std::lround(seconds / 60);
    std::snprintf(buf, sizeof buf, "%ld h %02ld min", m / 60, m % 60);
  }
  return buf;
}

std::string progress_line(const std::string& label, const std::string& unit, int done, int total,
                          double elapsed_s, const std::string& note) {
  std::string line = label + ": " + std::to_string(done);
  if (total > 0) line += "/" + std::to_string(total);
  line += " " + unit + ", " + format_duration(elapsed_s);
  const double left = seconds_to_go(done, total, elapsed_s);
  if (left >= 0 && done < total) line += ", about " + format_duration(left) + " to go";
  if (!note.empty()) line += " (" + note + ")";
  return line;
}

std::FILE* terminal_stderr() { return ::isatty(2) ? stderr : nullptr; }

Progress::Progress(std::string label, std::string unit, int total, std::FILE* out)
    : label_(std::move(label)), unit_(std::move(unit)), total_(total), out_(out),
      start_(std::chrono::steady_clock::now()), last_(start_) {}

void Progress::update(int done, const std::string& note) {
  if (!out_) return;
  const auto now = std::chrono::steady_clock::now();
  if (shown_ && now - last_ < kRedraw && !(total_ > 0 && done >= total_)) return;
  last_ = now;
  const std::string line =
      progress_line(label_, unit_, done, total_, std::chrono::duration<double>(now - start_).count(), note);
  // Blanks cover what is left of a longer previous line.
  std::fprintf(out_, "\r%s%*s", line.c_str(), int(width_ > line.size() ? width_ - line.size() : 0), "");
  std::fflush(out_);
  width_ = std::max(width_, line.size());
  shown_ = true;
}

void Progress::clear() {
  if (!out_ || !shown_) return;
  std::fprintf(out_, "\r%*s\r", int(width_), "");
  std::fflush(out_);
  shown_ = false;
  width_ = 0;
}

}  // namespace dtvr
