// The progress line (host/cli/progress.h) without a terminal: its estimate, its text,
// and what a Progress writes into a file standing in for the terminal (and that it
// writes nothing at all without one).
#include <unistd.h>

#include <catch2/catch.hpp>

#include <cstdio>
#include <string>

#include "host/cli/progress.h"

using namespace dtvr;

namespace {

// Everything written to `f` so far.
std::string contents(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string s;
  for (int c; (c = std::fgetc(f)) != EOF;) s += char(c);
  return s;
}

}  // namespace

TEST_CASE("progress: the time to go extrapolates the time per item", "[progress]") {
  CHECK(seconds_to_go(1, 4, 3.0) == Approx(9.0));
  CHECK(seconds_to_go(4, 4, 3.0) == Approx(0.0));
  CHECK(seconds_to_go(0, 4, 3.0) < 0);   // nothing done: no estimate yet
  CHECK(seconds_to_go(5, 0, 3.0) < 0);   // no total: none at all
  CHECK(seconds_to_go(6, 4, 3.0) == 0);  // more than planned: nothing left, not negative
}

TEST_CASE("progress: durations read as seconds, minutes or hours", "[progress]") {
  CHECK(format_duration(3.24) == "3.2 s");
  CHECK(format_duration(42.4) == "42 s");
  CHECK(format_duration(245) == "4 min 05 s");
  CHECK(format_duration(3725) == "1 h 02 min");
}

TEST_CASE("progress: the line says done of total, elapsed and time to go", "[progress]") {
  CHECK(progress_line("dtvr: reference", "rows", 128, 512, 4.0) ==
        "dtvr: reference: 128/512 rows, 4.0 s, about 12 s to go");
  CHECK(progress_line("dtvr orbit", "frames", 36, 36, 9.0) == "dtvr orbit: 36/36 frames, 9.0 s");
  CHECK(progress_line("x", "rows", 7, 0, 1.0) == "x: 7 rows, 1.0 s");
  CHECK(progress_line("x", "cases", 0, 7, 1.0, "12 rows") == "x: 0/7 cases, 1.0 s (12 rows)");
}

TEST_CASE("progress: drawn in place on the terminal, erased at the end", "[progress]") {
  std::FILE* f = std::tmpfile();
  REQUIRE(f);
  {
    Progress p("job", "rows", 3, f);
    p.update(1);  // the first update always draws
    p.update(3);  // so does the last
    const std::string s = contents(f);
    CHECK(s.rfind("\rjob: 1/3 rows, ", 0) == 0);
    CHECK(s.find("\rjob: 3/3 rows, ") != std::string::npos);
    CHECK(s.find('\n') == std::string::npos);  // one line, rewritten
  }
  const std::string s = contents(f);  // the destructor blanked the line and went back
  CHECK(s.back() == '\r');
  CHECK(s.find_last_not_of(' ', s.size() - 2) == s.rfind('\r', s.size() - 2));
  std::fclose(f);
}

TEST_CASE("progress: no terminal, no progress", "[progress]") {
  // stderr sent to a file, as under ctest, mpirun or a log: terminal_stderr() declines.
  std::FILE* f = std::tmpfile();
  REQUIRE(f);
  std::fflush(stderr);
  const int saved = ::dup(2);
  REQUIRE(::dup2(::fileno(f), 2) == 2);
  std::FILE* terminal = terminal_stderr();
  ::dup2(saved, 2);
  ::close(saved);
  CHECK(terminal == nullptr);
  std::fclose(f);
}
