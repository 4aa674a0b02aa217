#include "host/io/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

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

void write_bytes_atomically(const std::string& path, const char* what,
                            const std::function<std::string()>& make_bytes) {
  write_atomically(path, what, [&](const std::string& temporary) {
    const std::string bytes = make_bytes();
    std::FILE* file = std::fopen(temporary.c_str(), "wb");
    if (!file) throw Error(std::strerror(errno));
    bool written = std::fwrite(bytes.data(), 1, bytes.size(), file) == bytes.size() &&
                   std::fflush(file) == 0;
    int error = errno;
    // A full disk may show only at close, so its result counts too.
    if (std::fclose(file) != 0 && written) written = false, error = errno;
    if (!written) throw Error(std::strerror(error));
  });
}

void write_text_atomically(const std::string& path, const std::string& text) {
  write_bytes_atomically(path, "file", [&] { return text; });
}

}  // namespace dtvr
