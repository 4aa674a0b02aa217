#include "host/view/token.h"

#include <cstdint>
#include <random>

#include "host/core/error.h"

namespace dtvr {

std::string random_token() {
  std::random_device source;
  static const char* const kHex = "0123456789abcdef";
  std::string token;
  for (int word = 0; word < 4; ++word) {
    const uint32_t bits = source();
    for (int nibble = 0; nibble < 8; ++nibble) token += kHex[(bits >> (4 * nibble)) & 0xF];
  }
  return token;
}

void check_token(const std::string& token, const std::string& source) {
  const bool sized = token.size() >= 16 && token.size() <= 256;
  bool url_safe = true;
  for (char c : token)
    url_safe = url_safe && ((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                            c == '.' || c == '_' || c == '~' || c == '-');
  if (!sized || !url_safe)
    throw Error(source + ": expected 16 to 256 characters of A-Z, a-z, 0-9, '.', '_', '~', '-'");
}

bool same_token(const std::string& given, const std::string& expected) {
  if (given.size() != expected.size() || expected.empty()) return false;
  unsigned char difference = 0;
  for (size_t i = 0; i < expected.size(); ++i) difference |= static_cast<unsigned char>(given[i] ^ expected[i]);
  return difference == 0;
}

}  // namespace dtvr
