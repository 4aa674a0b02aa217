#include "host/io/data_root.h"

#include <cstdlib>
#include <filesystem>

#ifndef DTVR_DEFAULT_DATA
#define DTVR_DEFAULT_DATA "data"
#endif

namespace dtvr {

const char* const kDataRootPrefix = "$DTVR_DATA/";

bool data_root_from_environment() {
  const char* env = std::getenv("DTVR_DATA");
  return env && *env;
}

std::string data_root() {
  const std::string root = data_root_from_environment() ? std::getenv("DTVR_DATA") : DTVR_DEFAULT_DATA;
  return std::filesystem::absolute(root).lexically_normal().string();
}

std::string expand_data_root(const std::string& name) {
  const std::string prefix = kDataRootPrefix;
  if (name.compare(0, prefix.size(), prefix) != 0) return name;
  return (std::filesystem::path(data_root()) / name.substr(prefix.size())).lexically_normal().string();
}

}  // namespace dtvr
