// Progress of a long run, for a person at a terminal: one line on stderr, rewritten in
// place ("dtvr: reference: 120/512 rows, 3.2 s, about 10 s to go"), erased when the
// run ends. Where stderr is not a terminal (a log file, a pipe, mpirun's forwarding, the
// tests' captured stderr) nothing is written at all, so outputs stay as they were. The
// renderers only report counts through callbacks (RenderOptions::progress, run_orbit's
// on_frame); the command line owns the terminal.
#pragma once
#include <chrono>
#include <cstdio>
#include <string>

namespace dtvr {

// Seconds left if the remaining items take as long each as the done ones did; negative
// when that cannot be told yet (nothing done, or no total).
double seconds_to_go(int done, int total, double elapsed_s);

// "3.2 s", "42 s", "4 min 05 s", "1 h 02 min".
std::string format_duration(double seconds);

// The line without its carriage return: "LABEL: DONE/TOTAL UNIT, ELAPSED, about LEFT to
// go" (no total: "LABEL: DONE UNIT, ELAPSED"), then "(NOTE)" when a note is given.
std::string progress_line(const std::string& label, const std::string& unit, int done, int total,
                          double elapsed_s, const std::string& note = "");

// stderr when it is a terminal, else nullptr (no progress).
std::FILE* terminal_stderr();

// Not thread-safe: call update() from one thread at a time.
class Progress {
 public:
  // `out` nullptr: silent. `total` 0: unknown.
  Progress(std::string label, std::string unit, int total, std::FILE* out = terminal_stderr());
  ~Progress() { clear(); }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // Shows `done` items: the first call, the last item and otherwise at most a few
  // times a second (a terminal need not be redrawn for every row).
  void update(int done, const std::string& note = "");
  // Erases the line: before other output to the terminal (the next update() draws it
  // again), and in the destructor, so that an error message starts on a clean line.
  void clear();

 private:
  std::string label_, unit_;
  int total_;
  std::FILE* out_;
  std::chrono::steady_clock::time_point start_, last_;
  bool shown_ = false;
  size_t width_ = 0;  // of the line on screen, to erase it
};

}  // namespace dtvr
