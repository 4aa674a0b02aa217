// Image files: float RGBA OpenEXR (the renderer's exact output, SPEC §5) and 8-bit sRGB
// PNG composited over the scene's background. Each writer is its encoder from
// image_encode.h plus one atomic write, so a failed write never leaves a partial file
// at the target path (SPEC §5) and a file holds the bytes the viewer would send.
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>

#include <algorithm>
#include <cctype>
#include <exception>
#include <filesystem>

#include "host/core/error.h"
#include "host/io/atomic_file.h"
#include "host/io/image_encode.h"
#include "host/io/image_io.h"

namespace dtvr {

void write_exr(const Image& image, const std::string& path) {
  write_bytes_atomically(path, "EXR", [&] { return encode_exr(image); });
}

Image read_exr(const std::string& path) {
  try {
    Imf::InputFile in(path.c_str());
    const Imath::Box2i window = in.header().dataWindow();
    Image image(window.max.x - window.min.x + 1, window.max.y - window.min.y + 1);
    Imf::FrameBuffer frame;
    for (int c = 0; c < 4; ++c) {
      if (!in.header().channels().findChannel(kExrChannels[c]))
        throw Error(std::string("missing channel ") + kExrChannels[c]);
      // Slice::Make offsets the base pointer so that the data window's corner lands on
      // pixel (0, 0), whatever the file's window origin.
      frame.insert(kExrChannels[c], Imf::Slice::Make(Imf::FLOAT, image.rgba.data() + c, window,
                                                     4 * sizeof(float),
                                                     4 * sizeof(float) * size_t(image.width)));
    }
    in.setFrameBuffer(frame);
    in.readPixels(window.min.y, window.max.y);
    return image;
  } catch (const std::exception& e) {
    throw Error(path + ": cannot read EXR: " + e.what());
  }
}

void write_png(const Image& image, const glm::dvec4& background, const std::string& path) {
  write_bytes_atomically(path, "PNG", [&] { return encode_png(image, background); });
}

void write_image(const Image& image, const glm::dvec4& background, const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  if (extension == ".exr")
    write_exr(image, path);
  else if (extension == ".png")
    write_png(image, background, path);
  else
    throw Error(path + ": unsupported image extension (use .exr or .png)");
}

}  // namespace dtvr
