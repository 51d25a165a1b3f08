#include "engine/image.h"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <stb/stb_image.h>
#include <stb/stb_image_write.h>

#include "engine/error.h"
#include "engine/file_write.h"

namespace engine {

std::string encodePng(const Image& image) {
  if (image.width <= 0 || image.height <= 0 || image.rgba.size() != size_t(image.width) * image.height * 4)
    throw IoError("png", "image of " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                             " with " + std::to_string(image.rgba.size()) + " bytes");
  std::string out;
  auto append = [](void* context, void* data, int size) {
    static_cast<std::string*>(context)->append(static_cast<const char*>(data), size_t(size));
  };
  if (!stbi_write_png_to_func(append, &out, image.width, image.height, 4, image.rgba.data(), image.width * 4))
    throw IoError("png", "could not encode the image");
  return out;
}

void writePng(const std::string& path, const Image& image) { writeFileAtomically(path, encodePng(image)); }

Image readPng(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, "cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string bytes = ss.str();
  int w = 0, h = 0, channels = 0;
  stbi_uc* data = stbi_load_from_memory(reinterpret_cast<const stbi_uc*>(bytes.data()), int(bytes.size()), &w, &h,
                                        &channels, 4);
  if (!data) throw IoError(path, std::string("not a readable PNG (") + stbi_failure_reason() + ")");
  Image image(w, h);
  std::copy(data, data + size_t(w) * h * 4, image.rgba.begin());
  stbi_image_free(data);
  return image;
}

ImageDifference compareImages(const Image& a, const Image& b, int channelTolerance) {
  ImageDifference d;
  if (a.width != b.width || a.height != b.height) {
    d.fraction = 1.0;
    d.differingPixels = size_t(std::max(a.width * a.height, b.width * b.height));
    d.maxChannelDelta = 255;
    d.diff = a;
    return d;
  }
  d.diff = Image(a.width, a.height);
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const uint8_t* pa = a.pixel(x, y);
      const uint8_t* pb = b.pixel(x, y);
      int delta = 0;
      for (int c = 0; c < 4; ++c) delta = std::max(delta, std::abs(int(pa[c]) - int(pb[c])));
      d.maxChannelDelta = std::max(d.maxChannelDelta, delta);
      uint8_t* out = d.diff.pixel(x, y);
      if (delta > channelTolerance) {
        ++d.differingPixels;
        out[0] = 255, out[1] = 0, out[2] = 0;
      } else {
        for (int c = 0; c < 3; ++c) out[c] = uint8_t(pa[c] / 3);
      }
      out[3] = 255;
    }
  d.fraction = double(d.differingPixels) / (double(a.width) * a.height);
  return d;
}

}  // namespace engine
