#include "host/io/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>

#include "host/core/error.h"

namespace dtvr {

void write_atomically(const std::string& path, const char* what,
                      const std::function<void(const std::string&)>& write_to) {
  // pid and counter keep concurrent writers (threads, MPI ranks on a shared disk) apart.
  static std::atomic<unsigned> counter{0};
  const std::string temporary =
      path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  const std::string failed = path + ": cannot write " + what + ": ";
  std::error_code ignored;
  try {
    write_to(temporary);
  } catch (const std::exception& e) {
    std::filesystem::remove(temporary, ignored);
    throw Error(failed + e.what());
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    std::filesystem::remove(temporary, ignored);
    throw Error(failed + ec.message());
  }
}

void write_text_atomically(const std::string& path, const std::string& text) {
  write_atomically(path, "file", [&](const std::string& temporary) {
    std::ofstream out(temporary, std::ios::binary);
    if (!out) throw Error("cannot create the file");
    out << text;
    out.close();
    if (!out) throw Error("write failed");
  });
}

}  // namespace dtvr
