#include "host/cl/tuning.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "host/io/atomic_file.h"
#include "host/core/error.h"

namespace dtvr {

using nlohmann::json;

KernelTuning default_tuning(const std::string& device_type) {
  KernelTuning t;
  t.vector_width = device_type == "CPU" ? 16 : 1;
  t.local_x = 16;
  t.local_y = 8;
  return t;
}

std::string tuning_key(const DeviceInfo& device) { return device.name + " | " + device.driver; }

std::string tuning_file_path() {
  if (const char* p = std::getenv("DTVR_TUNING_FILE"); p && *p) return p;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/dtvr/tuning.json";
  if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.cache/dtvr/tuning.json";
  return ".dtvr_tuning.json";
}

void check_tuning(const KernelTuning& t, const std::string& where) {
  const int vw = t.vector_width;
  if (vw != 1 && vw != 4 && vw != 8 && vw != 16)
    throw Error(where + ": vector_width must be 1, 4, 8 or 16, got " + std::to_string(vw));
  if (t.local_x < 1 || t.local_x > 4096 || t.local_y < 1 || t.local_y > 1024)
    throw Error(where + ": local_x must be in [1, 4096] and local_y in [1, 1024], got " +
                std::to_string(t.local_x) + "x" + std::to_string(t.local_y));
}

// The whole file as JSON; null when it does not exist.
static json load_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return json();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("tuning file " + path + ": cannot read it");
  std::stringstream text;
  text << in.rdbuf();
  json j;
  try {
    j = json::parse(text.str());
  } catch (const json::exception& e) {
    throw Error("tuning file " + path + ": not valid JSON (" + std::string(e.what()) +
                "); fix or delete it");
  }
  if (!j.is_object() || !j.contains("devices") || !j["devices"].is_object())
    throw Error("tuning file " + path + ": expected {\"devices\": {...}}; fix or delete it");
  return j;
}

static KernelTuning entry_of(const json& e, const std::string& where) {
  if (!e.is_object()) throw Error(where + ": expected an object");
  KernelTuning t;
  const char* names[3] = {"vector_width", "local_x", "local_y"};
  int* fields[3] = {&t.vector_width, &t.local_x, &t.local_y};
  for (int i = 0; i < 3; ++i) {
    if (!e.contains(names[i]) || !e[names[i]].is_number_integer())
      throw Error(where + "." + names[i] + ": expected an integer");
    *fields[i] = e[names[i]].get<int>();
  }
  check_tuning(t, where);
  return t;
}

std::optional<KernelTuning> read_tuning(const std::string& path, const std::string& key) {
  const json j = load_file(path);
  if (j.is_null() || !j["devices"].contains(key)) return std::nullopt;
  return entry_of(j["devices"][key], "tuning file " + path + ": devices[\"" + key + "\"]");
}

void store_tuning(const std::string& path, const std::string& key, const KernelTuning& t) {
  check_tuning(t, "tuning for " + key);
  json j = load_file(path);
  if (j.is_null()) j = json{{"devices", json::object()}};
  j["devices"][key] = {{"vector_width", t.vector_width}, {"local_x", t.local_x}, {"local_y", t.local_y}};
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!dir.empty()) std::filesystem::create_directories(dir, ec);
  write_text_atomically(path, j.dump(2) + "\n");
}

KernelTuning tuning_for(const DeviceInfo& device) {
  return read_tuning(tuning_file_path(), tuning_key(device)).value_or(default_tuning(device.type));
}

}  // namespace dtvr
