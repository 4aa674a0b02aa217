// The access token of `dtvr view` (SPEC §7): 128 random bits in hex unless the user
// gives one, and the check every request passes through.
#pragma once
#include <string>

namespace dtvr {

// 32 hex digits from the system's random source (std::random_device reads /dev/urandom).
std::string random_token();
// A token given with --token or DTVR_VIEW_TOKEN: 16 to 256 characters of A-Z a-z 0-9 . _ ~ -,
// so that it travels in a URL as it is. Throws dtvr::Error naming `source`.
void check_token(const std::string& token, const std::string& source);
// Compares in time that depends on the lengths only, not on where the texts differ, so
// that response times do not reveal how much of a guessed token was right.
bool same_token(const std::string& given, const std::string& expected);

}  // namespace dtvr
