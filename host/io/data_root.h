// The data root of scene files (docs/scene.md, "Data root"): a volume path that begins
// with "$DTVR_DATA/" names a file under the folder of sample volumes, wherever a machine
// keeps it, so that one scene file works on the development machines (the shared folder
// beside the repository) and for a user who fetched the volumes (cmake/fetch_data.sh).
#pragma once
#include <string>

namespace dtvr {

// "$DTVR_DATA/": the prefix that expand_data_root replaces.
extern const char* const kDataRootPrefix;

// The environment variable DTVR_DATA when it is set and not empty, else the folder this
// build was configured with (CMake's DTVR_DEFAULT_DATA; by default ../shared/data beside
// the source tree, where the development machines keep the volumes). Made absolute.
std::string data_root();
// Whether data_root() came from the environment (for the hint of a missing file).
bool data_root_from_environment();

// `name` with a leading "$DTVR_DATA/" replaced by data_root(); other names unchanged.
std::string expand_data_root(const std::string& name);

}  // namespace dtvr
