#include "host/cli/option_values.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "host/core/error.h"

namespace dtvr {

double parse_double(const std::string& option, const std::string& s) {
  try {
    size_t used = 0;
    const double v = std::stod(s, &used);
    if (used == s.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  throw Error(option + ": expected a number, got \"" + s + "\"");
}

int parse_int(const std::string& option, const std::string& s, int lo, int hi) {
  try {
    size_t used = 0;
    const long v = std::stol(s, &used);
    if (used == s.size() && v >= lo && v <= hi) return int(v);
  } catch (const std::exception&) {
  }
  throw Error(option + ": expected an integer in [" + std::to_string(lo) + ", " +
              std::to_string(hi) + "], got \"" + s + "\"");
}

std::vector<int> parse_int_list(const std::string& option, const std::string& s, size_t count,
                                char sep, int lo, int hi) {
  std::vector<int> out;
  std::stringstream ss(s);
  std::string part;
  while (std::getline(ss, part, sep)) out.push_back(parse_int(option, part, lo, hi));
  if (out.size() != count)
    throw Error(option + ": expected " + std::to_string(count) + " integers, got \"" + s + "\"");
  return out;
}

std::vector<double> parse_double_list(const std::string& option, const std::string& s, char sep) {
  std::vector<double> out;
  for (size_t start = 0; start <= s.size();) {
    const size_t end = std::min(s.find(sep, start), s.size());
    out.push_back(parse_double(option, s.substr(start, end - start)));
    start = end + 1;
  }
  return out;
}

namespace {

// 0.5 as "0.5", 1 as "1" (for the bounds in messages).
std::string short_number(double v) {
  std::ostringstream ss;
  ss << v;
  return ss.str();
}

}  // namespace

double parse_double_between(const std::string& option, const std::string& s, double lo, double hi) {
  const double v = parse_double(option, s);
  if (!(v > lo && v < hi))
    throw Error(option + ": expected a number in (" + short_number(lo) + ", " + short_number(hi) + ")");
  return v;
}

std::vector<double> parse_double_list_between(const std::string& option, const std::string& s, char sep,
                                              double lo, double hi) {
  const std::vector<double> v = parse_double_list(option, s, sep);
  for (double x : v)
    if (!(x > lo && x < hi))
      throw Error(option + ": expected numbers in (" + short_number(lo) + ", " + short_number(hi) + "), got \"" +
                  s + "\"");
  return v;
}

double parse_positive_or_auto(const std::string& option, const std::string& s) {
  if (s == "auto") return 0.0;
  const double v = parse_double(option, s);
  if (!(v > 0)) throw Error(option + ": expected a positive number or auto");
  return v;
}

bool parse_switch(const std::string& option, const std::string& s) {
  return parse_choice(option, s, {"on", "off"}) == "on";
}

std::string parse_choice(const std::string& option, const std::string& s, const std::vector<std::string>& choices) {
  if (std::find(choices.begin(), choices.end(), s) != choices.end()) return s;
  std::string list;
  for (size_t i = 0; i < choices.size(); ++i)
    list += (i == 0 ? "" : i + 1 == choices.size() ? " or " : ", ") + choices[i];
  throw Error(option + ": expected " + list + ", got \"" + s + "\"");
}

}  // namespace dtvr
