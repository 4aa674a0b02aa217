// Values of command-line options, checked: every failure is a dtvr::Error naming the
// option ("--frames: expected an integer in [1, 100000], got \"x\""). Shared by dtvr and
// dtvr-bench.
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

}  // namespace dtvr
