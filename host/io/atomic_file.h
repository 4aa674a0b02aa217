// Atomic file output: the content goes to a temporary file beside the target, which is
// renamed onto the target only once complete, so a failed or interrupted write never
// leaves a partial file under the target's name (SPEC §5).
#pragma once
#include <functional>
#include <string>

namespace dtvr {

// Calls write_to(temporary_path), then renames it onto `path` (atomic within one file
// system). On any failure the temporary is removed and dtvr::Error("<path>: cannot
// write <what>: <reason>") is thrown; a write past `ulimit -f` is such a failure ("File
// too large"). SIGINT or SIGTERM while the temporary exists removes it, then ends the
// process as the signal would have (where the process left them at their default). Writes in one process take turns.
void write_atomically(const std::string& path, const char* what,
                      const std::function<void(const std::string&)>& write_to);
// Writes the bytes that make_bytes() returns to `path` atomically. make_bytes runs
// inside, so its errors (an encoder's) get the same "<path>: cannot write <what>: ".
void write_bytes_atomically(const std::string& path, const char* what,
                            const std::function<std::string()>& make_bytes);
// Writes `text` to `path` atomically.
void write_text_atomically(const std::string& path, const std::string& text);

}  // namespace dtvr
