// Small text helpers of the header readers (NRRD today; the other formats' readers
// later): case folding, trimming, splitting, bounded quoting of damaged input, and
// locale-independent number parsing that must consume the whole token.
#pragma once
#include <string>
#include <string_view>
#include <vector>

namespace dtvr {

std::string lower(std::string s);
std::string trim(std::string_view s);
std::vector<std::string> split_whitespace(const std::string& s);
// Quoted text for messages: bounded and printable, since a "header line" of a damaged
// file can be binary garbage.
std::string shown(std::string_view s);
// The whole of `s` as a number (a leading '+' allowed); false otherwise.
bool parse_int(std::string_view s, long long& out);
bool parse_double(std::string_view s, double& out);

}  // namespace dtvr
