#include "host/cl/kernel_source.h"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "host/core/error.h"

namespace dtvr {

// The tables add_kernel_files() added (a function's static: filled before any use).
static std::vector<const std::vector<KernelFile>*>& added_tables() {
  static std::vector<const std::vector<KernelFile>*> tables;
  return tables;
}

void add_kernel_files(const std::vector<KernelFile>& table) {
  std::vector<const std::vector<KernelFile>*>& tables = added_tables();
  if (std::find(tables.begin(), tables.end(), &table) == tables.end()) tables.push_back(&table);
}

static std::string raw_file(const std::string& name) {
  for (const std::vector<KernelFile>* table : added_tables())
    for (const KernelFile& f : *table)
      if (f.name == name) return f.text;
  if (const char* dir = std::getenv("DTVR_KERNEL_DIR")) {
    std::ifstream in(std::string(dir) + "/" + name);
    if (!in) throw Error(std::string("DTVR_KERNEL_DIR: cannot read ") + dir + "/" + name);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  for (const KernelFile& f : embedded_kernel_files())
    if (f.name == name) return f.text;
  throw Error("kernel source " + name + " is not embedded in this build");
}

static std::string expand(const std::string& name, std::set<std::string>& seen) {
  if (!seen.insert(name).second) return "";  // every header has include guards anyway
  static const std::regex include_line("^[ \t]*#[ \t]*include[ \t]*\"([^\"]+)\"[^\n]*$");
  std::istringstream in(raw_file(name));
  std::string out, line;
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_match(line, m, include_line))
      out += expand(m[1].str(), seen);
    else
      out += line + "\n";
  }
  return out;
}

std::string kernel_source(const std::string& name) {
  std::set<std::string> seen;
  return expand(name, seen);
}

}  // namespace dtvr
