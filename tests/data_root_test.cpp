// Tests of the data root of scene files (host/io/data_root.h): "$DTVR_DATA/NAME" volume
// paths follow the environment's DTVR_DATA, else the build's default, and a missing
// file there says how to fetch the sample volumes.
#include <cstdlib>
#include <filesystem>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "host/core/error.h"
#include "host/io/data_root.h"
#include "host/io/volume_io.h"
#include "tests/temp_dir.h"
#include "tests/volume_loading.h"

using namespace dtvr;

namespace {

// Sets DTVR_DATA (or unsets it, for nullptr) for one scope.
struct DataRootEnv {
  std::string saved;
  bool had = false;
  explicit DataRootEnv(const char* value) {
    if (const char* old = std::getenv("DTVR_DATA")) {
      had = true;
      saved = old;
    }
    if (value)
      ::setenv("DTVR_DATA", value, 1);
    else
      ::unsetenv("DTVR_DATA");
  }
  ~DataRootEnv() {
    if (had)
      ::setenv("DTVR_DATA", saved.c_str(), 1);
    else
      ::unsetenv("DTVR_DATA");
  }
};

std::string scene_file_of(const std::string& name) {
  return dtvr::testing::scene_with_volume({{"file", name}}, "/scenes").volume.file;
}

}  // namespace

TEST_CASE("data root: $DTVR_DATA/ paths follow the environment variable", "[data_root]") {
  const DataRootEnv env("/data/volumes");
  CHECK(data_root_from_environment());
  CHECK(data_root() == "/data/volumes");
  CHECK(scene_file_of("$DTVR_DATA/engine.nrrd") == "/data/volumes/engine.nrrd");
  CHECK(scene_file_of("$DTVR_DATA/sub/../x.nii.gz") == "/data/volumes/x.nii.gz");
  // Only the exact prefix is expanded; other paths stay scene-relative as before.
  CHECK(scene_file_of("$DTVR_DATAX/a.nrrd") == "/scenes/$DTVR_DATAX/a.nrrd");
  CHECK(scene_file_of("data/a.nrrd") == "/scenes/data/a.nrrd");
  CHECK(scene_file_of("/abs/a.nrrd") == "/abs/a.nrrd");
}

TEST_CASE("data root: unset or empty DTVR_DATA gives the build's default, made absolute", "[data_root]") {
  std::string unset_root;
  {
    const DataRootEnv env(nullptr);
    CHECK_FALSE(data_root_from_environment());
    unset_root = data_root();
    CHECK(std::filesystem::path(unset_root).is_absolute());
    CHECK(scene_file_of("$DTVR_DATA/engine.nrrd") == unset_root + "/engine.nrrd");
  }
  const DataRootEnv empty("");
  CHECK(data_root() == unset_root);
  const DataRootEnv relative("rel/dir");
  CHECK(data_root() == (std::filesystem::current_path() / "rel/dir").string());
}

TEST_CASE("data root: a volume missing under it names the fix", "[data_root]") {
  dtvr::testing::TempDir dir;
  const DataRootEnv env(dir.path.c_str());
  VolumeDesc d;
  d.file = scene_file_of("$DTVR_DATA/engine.nrrd");
  CHECK_THROWS_WITH(load_volume(d), dir.file("engine.nrrd") + ": no such file (DTVR_DATA is " +
                                        dir.path.string() + "; fetch the sample volumes with "
                                        "cmake/fetch_data.sh DIR, then set DTVR_DATA=DIR)");
}
