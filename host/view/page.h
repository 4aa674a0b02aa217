// The viewer's page: the files of host/view/page/, embedded in the binary at build time
// (cmake/EmbedKernels.cmake dtvr_embed_files), so `dtvr view` serves them from anywhere.
#pragma once
#include <string>
#include <vector>

namespace dtvr {

struct PageFile {
  std::string name;  // "index.html", "viewer.js", ...
  std::string text;
};

const std::vector<PageFile>& embedded_page_files();
// The file called `name`, or nullptr.
const PageFile* find_page_file(const std::string& name);
// The Content-Type for a file name, by its extension.
std::string content_type(const std::string& name);

}  // namespace dtvr
