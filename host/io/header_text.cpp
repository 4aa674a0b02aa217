#include "host/io/header_text.h"

#include <cctype>
#include <charconv>
#include <sstream>

namespace dtvr {

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(std::string_view s) {
  const char* ws = " \t\r\n";
  const size_t b = s.find_first_not_of(ws);
  if (b == std::string_view::npos) return "";
  return std::string(s.substr(b, s.find_last_not_of(ws) - b + 1));
}

std::vector<std::string> split_whitespace(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string t; in >> t;) out.push_back(t);
  return out;
}

std::string shown(std::string_view s) {
  std::string out = "'";
  for (size_t i = 0; i < s.size() && i < 60; ++i)
    out += std::isprint(static_cast<unsigned char>(s[i])) ? s[i] : '?';
  if (s.size() > 60) out += "...";
  return out + "'";
}

template <typename T>
static bool parse_whole(std::string_view s, T& out) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
}

bool parse_int(std::string_view s, long long& out) { return parse_whole(s, out); }
bool parse_double(std::string_view s, double& out) { return parse_whole(s, out); }

}  // namespace dtvr
