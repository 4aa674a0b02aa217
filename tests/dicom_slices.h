// Tiny DICOM slices written by GDCM's own writer: the series of tests/dicom_test.cpp and
// the seed corpus of the DICOM modes of tests/fuzz/fuzz_volume.cpp (make_dicom_seeds).
// One CT slice of size x size uint16 (or uint8) at 0.5 x 0.75 mm, pixel (x, y) holding
// value + x.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <gdcmAttribute.h>
#include <gdcmImageWriter.h>
#include <gdcmTrace.h>

namespace dtvr::testing {

struct SliceSpec {
  int size = 16;
  double z = 0;  // Image Position (Patient) z
  int value = 0;  // pixel (x, y) holds value + x
  std::string series = "1.2.826.0.1.3680043.2.1125.1";
  double slope = 1.0, inter = 0.0;
  double orientation[6] = {1, 0, 0, 0, 1, 0};
  bool uint8 = false;  // 8-bit pixels instead of 16
};

template <typename Attr>
void put_attribute(gdcm::DataSet& ds, const Attr& a) {
  ds.Replace(a.GetAsDataElement());
}

// The pixel data element of `s`: value + x at (x, y), 1 or 2 bytes a pixel.
inline gdcm::DataElement slice_pixel_data(const SliceSpec& s) {
  const int bytes = s.uint8 ? 1 : 2;
  std::vector<char> pixels(size_t(s.size * s.size * bytes));
  for (int i = 0; i < s.size * s.size; ++i) {
    const uint16_t v = uint16_t(s.value + i % s.size);
    for (int b = 0; b < bytes; ++b) pixels[size_t(i * bytes + b)] = char((v >> (8 * b)) & 0xff);  // little-endian
  }
  gdcm::DataElement data(gdcm::Tag(0x7fe0, 0x0010));
  data.SetByteValue(pixels.data(), uint32_t(pixels.size()));
  return data;
}

// Writes the slice; false if GDCM's writer fails.
inline bool write_slice(const std::string& path, const SliceSpec& s) {
  gdcm::Trace::SetWarning(false);  // "no PhotometricInterpretation found" while writing
  gdcm::ImageWriter w;
  gdcm::Image& im = w.GetImage();
  im.SetNumberOfDimensions(3);  // so that SetOrigin keeps z (GDCM copies NumberOfDimensions values)
  im.SetDimension(0, unsigned(s.size));
  im.SetDimension(1, unsigned(s.size));
  im.SetDimension(2, 1);
  im.SetPixelFormat(s.uint8 ? gdcm::PixelFormat::UINT8 : gdcm::PixelFormat::UINT16);
  im.SetPhotometricInterpretation(gdcm::PhotometricInterpretation::MONOCHROME2);
  im.SetSpacing(0, 0.5);
  im.SetSpacing(1, 0.75);
  im.SetSpacing(2, 1.0);
  const double origin[3] = {-4, -6, s.z};
  im.SetOrigin(origin);
  im.SetDirectionCosines(s.orientation);
  im.SetSlope(s.slope);
  im.SetIntercept(s.inter);
  im.SetDataElement(slice_pixel_data(s));
  gdcm::DataSet& ds = w.GetFile().GetDataSet();
  gdcm::Attribute<0x0008, 0x0016> sop_class;  // CT Image Storage: GDCM then writes the position
  sop_class.SetValue("1.2.840.10008.5.1.4.1.1.2");
  put_attribute(ds, sop_class);
  gdcm::Attribute<0x0020, 0x000e> series;
  series.SetValue(s.series.c_str());
  put_attribute(ds, series);
  w.SetFileName(path.c_str());
  return w.Write();
}

}  // namespace dtvr::testing
