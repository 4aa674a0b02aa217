// This fuzz process's folder for the files it writes per input, under the temporary
// folder and named by the target and the process id (several targets and libFuzzer's
// -fork jobs run at once), removed when the process exits.
#pragma once
#include <unistd.h>

#include <filesystem>
#include <string>

namespace dtvr::fuzz {

struct ProcessFolder {
  std::filesystem::path path;
  explicit ProcessFolder(const std::string& target)
      : path(std::filesystem::temp_directory_path() / (target + "_" + std::to_string(::getpid()))) {
    std::filesystem::create_directories(path);
  }
  ~ProcessFolder() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

}  // namespace dtvr::fuzz
