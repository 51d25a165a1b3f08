#pragma once
// Image: 8-bit RGBA pixels, top row first, as the renderer reads them back and PNG files hold them.
// PNG reading and writing go through stb (libstb-dev); writes are atomic (file_write.h).

#include <cstdint>
#include <string>
#include <vector>

namespace engine {

struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgba;  // width * height * 4 bytes, row 0 at the top

  Image() = default;
  Image(int w, int h) : width(w), height(h), rgba(size_t(w) * size_t(h) * 4, 0) {}
  uint8_t* pixel(int x, int y) { return rgba.data() + (size_t(y) * size_t(width) + size_t(x)) * 4; }
  const uint8_t* pixel(int x, int y) const { return rgba.data() + (size_t(y) * size_t(width) + size_t(x)) * 4; }
};

std::string encodePng(const Image& image);
void writePng(const std::string& path, const Image& image);  // throws IoError
Image readPng(const std::string& path);                      // throws IoError (missing, not a PNG)

// How two images of the same size differ: a pixel differs when any channel differs by more than
// channelTolerance (0 to 255). diff shows differing pixels in red over a dimmed copy of `a`.
struct ImageDifference {
  size_t differingPixels = 0;
  double fraction = 0;  // differingPixels / all pixels; 1 when the sizes differ
  int maxChannelDelta = 0;
  Image diff;
};
ImageDifference compareImages(const Image& a, const Image& b, int channelTolerance);

}  // namespace engine
