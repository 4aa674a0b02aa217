// Command-line options declared once: each OptionSpec names an option, says how its
// value is read and checked (with its range), what scene key it overrides or which
// render setting it sets, and its help text. The same declarations drive parsing
// (parse_options), the checks of every value (before any file is read or frame
// rendered) and --help (format_options). dtvr (host/cli/main.cpp), dtvr-bench and
// dtvr-micro (bench/) declare their options this way; the options they share with
// dtvr come from one table (host/cli/render_options.h).
#pragma once
#include <functional>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "host/core/scene.h"
#include "host/methods/render.h"

namespace dtvr {

// A value once read: text, an integer, a number, a switch, a list, or (for a flag,
// which takes no value) nothing.
using OptionValue =
    std::variant<std::monostate, std::string, int, double, bool, std::vector<int>, std::vector<double>>;

// Reads an option's text into its value; throws dtvr::Error naming the option, with the
// texts of option_values.h ("--frames: expected an integer in [1, 100000], got \"x\"").
using ValueReader = std::function<OptionValue(const std::string& option, const std::string& text)>;

namespace read {
ValueReader text();
ValueReader integer(int lo, int hi);
ValueReader integers(size_t count, char sep, int lo, int hi);  // "2,2,1", "512x512"
ValueReader number();                                          // any finite number
ValueReader number_between(double lo, double hi);              // in the open interval (lo, hi)
ValueReader numbers_between(char sep, double lo, double hi);   // "0.03,0.01", each in (lo, hi)
ValueReader positive_or_auto();                                // "auto" reads as 0
ValueReader on_off();                                          // a bool
ValueReader one_of(const std::vector<std::string>& choices);   // the text, one of `choices`
// The text, checked by a parser of the layer that owns the names (parse_method, ...),
// which throws dtvr::Error with its own message.
ValueReader checked_by(std::function<void(const std::string&)> parse);
}  // namespace read

// One option. The fields after `read` may be left out of a brace-initialiser.
struct OptionSpec {
  std::string name;     // "--bricks"
  std::string metavar;  // "X,Y,Z" in --help; empty for a flag
  ValueReader read;     // null: a flag (no value)
  // The scene key (SPEC §4) the option overrides, "" if none; --help says "overrides KEY".
  std::string scene_key = {};
  std::string help = {};  // may hold "\n" for further lines
  std::function<void(const OptionValue&, Scene&)> to_scene = {};           // sets scene_key
  std::function<void(const OptionValue&, RenderOptions&)> to_options = {};  // a render setting
};

// The options given on one command line, read and checked. Every occurrence is kept:
// get() and the to_scene / to_options take the last, all() gives each (--scene ...).
class OptionValues {
 public:
  bool has(const std::string& name) const { return given_.count(name) > 0; }
  // The value of the last occurrence, or `fallback` when the option was not given.
  template <typename T>
  T get(const std::string& name, T fallback) const {
    const auto it = given_.find(name);
    return it == given_.end() ? fallback : std::get<T>(it->second.values.back());
  }
  // Every occurrence, in order (a repeatable option).
  template <typename T>
  std::vector<T> all(const std::string& name) const {
    std::vector<T> out;
    const auto it = given_.find(name);
    if (it != given_.end())
      for (const OptionValue& v : it->second.values) out.push_back(std::get<T>(v));
    return out;
  }
  // Arguments that parse_options passed through untouched (see its `pass_prefix`).
  const std::vector<std::string>& passed() const { return passed_; }

  // Applies every given option's to_scene / to_options.
  void override_scene(Scene& scene) const;
  void set_render_options(RenderOptions& options) const;

  // What parse_options fills in.
  void add(const OptionSpec& spec, OptionValue value);
  void pass(const std::string& argument) { passed_.push_back(argument); }

 private:
  struct Given {
    OptionSpec spec;  // a copy: the values outlive the table they were read with
    std::vector<OptionValue> values;
  };
  std::map<std::string, Given> given_;
  std::vector<std::string> passed_;
};

// Reads `args` ("--name value" or "--name=value" pairs, flags alone) against `specs`.
// Throws dtvr::Error: "NAME: missing value", "NAME: unknown option (see `PROGRAM
// --help`)", or the reader's message for a bad value. Arguments that begin with
// `pass_prefix` (when not empty) are kept in passed() instead of being refused.
OptionValues parse_options(const std::vector<OptionSpec>& specs, const std::vector<std::string>& args,
                           const std::string& program, const std::string& pass_prefix = "");

// argv[first..argc) as strings.
std::vector<std::string> arguments(int argc, char** argv, int first);

// The --help lines of `specs`: "    --name METAVAR   help", the help at column 33.
std::string format_options(const std::vector<OptionSpec>& specs);

// `specs` followed by `more` (a command's own options after shared ones).
std::vector<OptionSpec> concat(std::vector<OptionSpec> specs, const std::vector<OptionSpec>& more);

}  // namespace dtvr
