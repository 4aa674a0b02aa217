// Writes the seeds of fuzz_hdf5 (corpus/fuzz_hdf5/): small valid HDF5 files, one a
// storage layout and type the reader handles (contiguous, compact, chunked with shuffle
// and gzip, big-endian uint16, float64, element_size_um), in both the oldest and the
// newest file format the library writes (superblock 0 with symbol-table groups, and
// superblock 3 with compact links and version 2 object headers), so that the fuzzer
// starts from both parsers. Each seed is fuzz_hdf5.cpp's mode byte and then the file.
// Usage: make_hdf5_seeds FOLDER (not built by CI: cmake --build build-fuzz --target make_hdf5_seeds)
#include <hdf5.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace {

struct Seed {
  std::string name;
  H5D_layout_t layout = H5D_CONTIGUOUS;
  hid_t file_type = H5T_STD_U8LE;
  bool spacing = false;
  char mode = '0';  // fuzz_hdf5.cpp: '0' load_hdf5, '1' open_hdf5 and boxes
};

void write_dataset(hid_t file, const Seed& s) {
  const hsize_t shape[3] = {3, 4, 5}, chunk[3] = {2, 2, 3}, three = 3;
  const hid_t space = H5Screate_simple(3, shape, nullptr), dcpl = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_layout(dcpl, s.layout);
  if (s.layout == H5D_CHUNKED) {
    H5Pset_chunk(dcpl, 3, chunk);
    H5Pset_shuffle(dcpl);
    H5Pset_deflate(dcpl, 6);
  }
  const hid_t ds = H5Dcreate2(file, "/density", s.file_type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
  std::vector<double> values(60);
  for (size_t i = 0; i < values.size(); ++i) values[i] = double(i * 37 % 61);
  H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
  if (s.spacing) {
    const double um[3] = {2.0, 1.0, 0.5};
    const hid_t aspace = H5Screate_simple(1, &three, nullptr);
    const hid_t attr = H5Acreate2(ds, "element_size_um", H5T_IEEE_F32LE, aspace, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(attr, H5T_NATIVE_DOUBLE, um);
    H5Aclose(attr);
    H5Sclose(aspace);
  }
  H5Dclose(ds);
  H5Pclose(dcpl);
  H5Sclose(space);
}

bool write_seed(const std::string& folder, const Seed& s, bool latest) {
  const std::string scratch = folder + "/scratch.h5";
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  if (latest) H5Pset_libver_bounds(fapl, H5F_LIBVER_LATEST, H5F_LIBVER_LATEST);
  const hid_t file = H5Fcreate(scratch.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  if (file < 0) return false;
  write_dataset(file, s);
  H5Fclose(file);
  H5Pclose(fapl);
  std::ifstream in(scratch, std::ios::binary);
  const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  std::remove(scratch.c_str());
  std::ofstream(folder + "/" + s.name + (latest ? "_v3" : "_v0"), std::ios::binary) << s.mode << bytes;
  return bytes.size() > 8;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const std::vector<Seed> seeds = {
      {"contiguous_u8", H5D_CONTIGUOUS, H5T_STD_U8LE, false, '0'},
      {"compact_i16", H5D_COMPACT, H5T_STD_I16LE, false, '1'},
      {"chunked_gzip_shuffle_u16", H5D_CHUNKED, H5T_STD_U16LE, false, '0'},
      {"chunked_gzip_boxes", H5D_CHUNKED, H5T_STD_U16LE, false, '1'},
      {"contiguous_u16be_spacing", H5D_CONTIGUOUS, H5T_STD_U16BE, true, '1'},
      {"contiguous_f64_spacing", H5D_CONTIGUOUS, H5T_IEEE_F64LE, true, '0'},
  };
  bool ok = true;
  for (const Seed& s : seeds) ok = write_seed(argv[1], s, false) && write_seed(argv[1], s, true) && ok;
  return ok ? 0 : 1;
}
