// A dtvr-bench command: its name, its lines in --help, its options (declared once, with
// host/cli/options.h; those it shares with dtvr come from host/cli/render_options.h) and
// what runs it with the options read from its command line.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "host/cli/options.h"

namespace dtvr {

struct BenchCommand {
  std::string name;         // "accuracy"
  std::string synopsis;     // what follows "dtvr-bench NAME" in the usage line
  std::string description;  // the lines under it, each indented, each ending in "\n"
  std::vector<OptionSpec> options;
  std::function<int(const OptionValues&)> run;
};

// Each command's file defines its own: render_bench_command() (render_bench.cpp),
// accuracy_bench_command() (accuracy_bench.h), and so on.

}  // namespace dtvr
