#include "host/view/page.h"

#include <algorithm>

namespace dtvr {

const PageFile* find_page_file(const std::string& name) {
  const std::vector<PageFile>& files = embedded_page_files();
  const auto it = std::find_if(files.begin(), files.end(), [&](const PageFile& f) { return f.name == name; });
  return it == files.end() ? nullptr : &*it;
}

std::string content_type(const std::string& name) {
  const auto ends_with = [&](const char* ext) {
    const std::string e(ext);
    return name.size() >= e.size() && name.compare(name.size() - e.size(), e.size(), e) == 0;
  };
  if (ends_with(".html")) return "text/html; charset=utf-8";
  if (ends_with(".js")) return "text/javascript; charset=utf-8";
  if (ends_with(".css")) return "text/css; charset=utf-8";
  if (ends_with(".svg")) return "image/svg+xml";
  return "text/plain; charset=utf-8";
}

}  // namespace dtvr
