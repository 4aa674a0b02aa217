// Values of command-line options, checked: every failure is a dtvr::Error naming the
// option ("--frames: expected an integer in [1, 100000], got \"x\""). These are the
// texts of the one error line of SPEC §5; the readers of options.h use them.
#pragma once
#include <string>
#include <vector>

namespace dtvr {

double parse_double(const std::string& option, const std::string& s);
int parse_int(const std::string& option, const std::string& s, int lo, int hi);
// `count` integers separated by `sep` ("2,2,1", "512x512").
std::vector<int> parse_int_list(const std::string& option, const std::string& s, size_t count,
                                char sep, int lo, int hi);
// Numbers separated by `sep`, as many as given ("0.03,0.01"); an empty part is an error.
std::vector<double> parse_double_list(const std::string& option, const std::string& s, char sep);
// A number in the open interval (lo, hi).
double parse_double_between(const std::string& option, const std::string& s, double lo, double hi);
// Numbers separated by `sep`, each in the open interval (lo, hi).
std::vector<double> parse_double_list_between(const std::string& option, const std::string& s, char sep,
                                              double lo, double hi);
// A positive number, or "auto" (read as 0).
double parse_positive_or_auto(const std::string& option, const std::string& s);
// "on" or "off".
bool parse_switch(const std::string& option, const std::string& s);
// One of `choices`, returned as given.
std::string parse_choice(const std::string& option, const std::string& s, const std::vector<std::string>& choices);

}  // namespace dtvr
