#include "host/cli/options.h"

#include <sstream>

// Why CLI11, and why wrapped: CLI11 (Debian's libcli11-dev 2.1.2) splits the command
// line ("--name value", "--name=value", a value that starts with '-', every occurrence
// of a repeated option) and lays out --help, which is what a maintained parser does
// well. Its error texts ("The following arguments were not expected: ...", "--size: 1
// required WxH missing") are not the one-line messages dtvr has always printed and its
// tests and scripts read (SPEC §5), so parse_options maps its two parse errors back to
// ours. The values are read after it by the readers below, with the texts of
// option_values.h. They are not CLI11 validators: those run inside CLI11's parse, before
// an unknown option can be reported (dtvr has always reported that first), and CLI11
// puts the option's name in front of their message itself.
#include <CLI/CLI.hpp>

#include "host/cli/option_values.h"
#include "host/core/error.h"

namespace dtvr {

namespace read {

ValueReader text() {
  return [](const std::string&, const std::string& s) { return OptionValue(s); };
}

ValueReader integer(int lo, int hi) {
  return [=](const std::string& o, const std::string& s) { return OptionValue(parse_int(o, s, lo, hi)); };
}

ValueReader integers(size_t count, char sep, int lo, int hi) {
  return [=](const std::string& o, const std::string& s) {
    return OptionValue(parse_int_list(o, s, count, sep, lo, hi));
  };
}

ValueReader number() {
  return [](const std::string& o, const std::string& s) { return OptionValue(parse_double(o, s)); };
}

ValueReader number_between(double lo, double hi) {
  return [=](const std::string& o, const std::string& s) {
    return OptionValue(parse_double_between(o, s, lo, hi));
  };
}

ValueReader numbers_between(char sep, double lo, double hi) {
  return [=](const std::string& o, const std::string& s) {
    return OptionValue(parse_double_list_between(o, s, sep, lo, hi));
  };
}

ValueReader positive_or_auto() {
  return [](const std::string& o, const std::string& s) { return OptionValue(parse_positive_or_auto(o, s)); };
}

ValueReader on_off() {
  return [](const std::string& o, const std::string& s) { return OptionValue(parse_switch(o, s)); };
}

ValueReader one_of(const std::vector<std::string>& choices) {
  return [=](const std::string& o, const std::string& s) { return OptionValue(parse_choice(o, s, choices)); };
}

ValueReader checked_by(std::function<void(const std::string&)> parse) {
  return [=](const std::string&, const std::string& s) {
    parse(s);
    return OptionValue(s);
  };
}

}  // namespace read

void OptionValues::add(const OptionSpec& spec, OptionValue value) {
  auto it = given_.find(spec.name);
  if (it == given_.end()) it = given_.emplace(spec.name, Given{spec, {}}).first;
  it->second.values.push_back(std::move(value));
}

void OptionValues::override_scene(Scene& scene) const {
  for (const auto& [name, g] : given_)
    if (g.spec.to_scene) g.spec.to_scene(g.values.back(), scene);
}

void OptionValues::set_render_options(RenderOptions& options) const {
  for (const auto& [name, g] : given_)
    if (g.spec.to_options) g.spec.to_options(g.values.back(), options);
}

namespace {

// The part of an argument before any "=value".
std::string option_name(const std::string& argument) { return argument.substr(0, argument.find('=')); }

// One CLI11 option per spec: values taken one an occurrence, every occurrence kept.
std::vector<CLI::Option*> declare(CLI::App& app, const std::vector<OptionSpec>& specs) {
  std::vector<CLI::Option*> out;
  for (const OptionSpec& s : specs) {
    const std::string help = s.scene_key.empty() ? s.help
                             : s.help.empty()    ? "overrides " + s.scene_key
                                                 : "overrides " + s.scene_key + ": " + s.help;
    CLI::Option* o = s.read ? app.add_option(s.name, help)->expected(1)->type_name(s.metavar)
                            : app.add_flag(s.name, help);
    out.push_back(o->multi_option_policy(CLI::MultiOptionPolicy::TakeAll));
  }
  return out;
}

}  // namespace

OptionValues parse_options(const std::vector<OptionSpec>& specs, const std::vector<std::string>& args,
                           const std::string& program, const std::string& pass_prefix) {
  CLI::App app;
  app.set_help_flag();  // "--help" is a command of its own, as it always was
  app.allow_extras();   // unknown arguments are reported below, in our words
  const std::vector<CLI::Option*> options = declare(app, specs);
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 pops from the back
  try {
    app.parse(reversed);
  } catch (const CLI::ArgumentMismatch&) {
    // Raised only when the arguments run out before an option's value: the last one.
    throw Error(option_name(args.back()) + ": missing value");
  } catch (const CLI::ParseError& e) {
    throw Error(e.what());
  }
  OptionValues values;
  for (const std::string& extra : app.remaining()) {
    if (!pass_prefix.empty() && extra.rfind(pass_prefix, 0) == 0) {
      values.pass(extra);
      continue;
    }
    throw Error(option_name(extra) + ": unknown option (see `" + program + " --help`)");
  }
  for (size_t i = 0; i < specs.size(); ++i) {
    const OptionSpec& s = specs[i];
    if (!s.read) {
      if (options[i]->count() > 0) values.add(s, OptionValue());
      continue;
    }
    for (const std::string& text : options[i]->results()) values.add(s, s.read(s.name, text));
  }
  return values;
}

std::vector<std::string> arguments(int argc, char** argv, int first) {
  std::vector<std::string> out;
  for (int i = first; i < argc; ++i) out.push_back(argv[i]);
  return out;
}

std::string format_options(const std::vector<OptionSpec>& specs) {
  CLI::App app;
  const std::vector<CLI::Option*> options = declare(app, specs);
  CLI::Formatter formatter;
  formatter.column_width(31);  // + the two spaces of indent added below: help at column 33
  std::string out;
  for (const CLI::Option* o : options) {
    std::istringstream lines(formatter.make_option(o, false));
    for (std::string line; std::getline(lines, line);) out += "  " + line + "\n";
  }
  return out;
}

std::vector<OptionSpec> concat(std::vector<OptionSpec> specs, const std::vector<OptionSpec>& more) {
  specs.insert(specs.end(), more.begin(), more.end());
  return specs;
}

}  // namespace dtvr
