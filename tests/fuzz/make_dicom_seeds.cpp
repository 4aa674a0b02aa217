// Writes the DICOM seeds of fuzz_volume (corpus/fuzz_volume_dicom/dicom_*): 4x4 slices made by
// GDCM's writer (tests/dicom_slices.h), uncompressed and in the compressed transfer
// syntaxes whose decoders GDCM runs on load (RLE, JPEG lossless, JPEG-LS, JPEG 2000),
// each prefixed with fuzz_volume.cpp's mode byte ('6': one slice, '7': two slices).
// Usage: make_dicom_seeds FOLDER
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>

#include <gdcmImageChangeTransferSyntax.h>
#include <gdcmImageReader.h>

#include "tests/dicom_slices.h"

namespace {

using dtvr::testing::SliceSpec;

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The slice's file, re-encoded in `syntax` unless it is the writer's own.
std::string slice_bytes(const std::string& scratch, const SliceSpec& s,
                        gdcm::TransferSyntax::TSType syntax = gdcm::TransferSyntax::ExplicitVRLittleEndian) {
  if (!dtvr::testing::write_slice(scratch, s)) return {};
  if (syntax == gdcm::TransferSyntax::ExplicitVRLittleEndian) return bytes_of(scratch);
  gdcm::ImageReader reader;
  reader.SetFileName(scratch.c_str());
  if (!reader.Read()) return {};
  gdcm::ImageChangeTransferSyntax change;
  change.SetTransferSyntax(syntax);
  change.SetInput(reader.GetImage());
  if (!change.Change()) return {};
  gdcm::ImageWriter writer;
  writer.SetFile(reader.GetFile());
  writer.SetImage(change.GetOutput());
  writer.SetFileName(scratch.c_str());
  return writer.Write() ? bytes_of(scratch) : std::string();
}

bool write_seed(const std::string& path, const std::string& contents) {
  if (contents.size() < 2) return false;
  std::ofstream(path, std::ios::binary) << contents;
  return true;
}

// mode '7': the first slice's length in two bytes, little-endian, then both slices.
std::string two_slices(const std::string& a, const std::string& b) {
  return std::string("7") + char(a.size() & 0xff) + char(a.size() >> 8 & 0xff) + a + b;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const std::string dir = argv[1], scratch = dir + "/.scratch.dcm";
  SliceSpec s;
  s.size = 4;
  SliceSpec rescaled = s;
  rescaled.uint8 = true;
  rescaled.slope = 2.0;
  rescaled.inter = -10.0;
  SliceSpec above = s;
  above.z = 2.0;
  above.value = 100;
  bool ok = write_seed(dir + "/dicom_u16", "6" + slice_bytes(scratch, s));
  ok &= write_seed(dir + "/dicom_u8_rescaled", "6" + slice_bytes(scratch, rescaled));
  ok &= write_seed(dir + "/dicom_rle", "6" + slice_bytes(scratch, s, gdcm::TransferSyntax::RLELossless));
  ok &= write_seed(dir + "/dicom_jpeg_lossless", "6" + slice_bytes(scratch, s, gdcm::TransferSyntax::JPEGLosslessProcess14_1));
  ok &= write_seed(dir + "/dicom_jpegls", "6" + slice_bytes(scratch, s, gdcm::TransferSyntax::JPEGLSLossless));
  // 16x16: GDCM 3.0.21's JPEG 2000 encoder sizes its output buffer by the input's bytes,
  // and a 4x4 slice's codestream overflows it (an ASan report in the writer, not the reader).
  SliceSpec larger = s;
  larger.size = 16;
  ok &= write_seed(dir + "/dicom_jpeg2000", "6" + slice_bytes(scratch, larger, gdcm::TransferSyntax::JPEG2000Lossless));
  ok &= write_seed(dir + "/dicom_two", two_slices(slice_bytes(scratch, s), slice_bytes(scratch, above)));
  std::remove(scratch.c_str());
  if (!ok) std::cerr << "make_dicom_seeds: GDCM could not write every seed\n";
  return ok ? 0 : 1;
}
