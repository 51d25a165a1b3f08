#include "engine/image.h"

#include <gtest/gtest.h>

#include "engine/error.h"
#include "test_support.h"

namespace {

using namespace engine;

Image gradient(int w, int h) {
  Image image(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      uint8_t* p = image.pixel(x, y);
      p[0] = uint8_t(x * 255 / (w - 1)), p[1] = uint8_t(y * 255 / (h - 1)), p[2] = uint8_t((x + y) % 256), p[3] = 255;
    }
  return image;
}

TEST(Image, PngRoundTripsExactly) {
  const Image a = gradient(37, 23);  // odd sizes: no row padding assumed
  const std::string path = test::scratchDir("png") + "/a.png";
  writePng(path, a);
  const Image b = readPng(path);
  EXPECT_EQ(b.width, 37);
  EXPECT_EQ(b.height, 23);
  EXPECT_EQ(a.rgba, b.rgba);
}

TEST(Image, ComparisonCountsPixelsBeyondTheTolerance) {
  const Image a = gradient(10, 10);
  Image b = a;
  b.pixel(3, 4)[1] = uint8_t(b.pixel(3, 4)[1] + 9);   // within a tolerance of 10
  b.pixel(7, 1)[2] = uint8_t(b.pixel(7, 1)[2] ^ 0x80); // far off
  const ImageDifference d = compareImages(a, b, 10);
  EXPECT_EQ(d.differingPixels, 1u);
  EXPECT_DOUBLE_EQ(d.fraction, 0.01);
  EXPECT_EQ(d.maxChannelDelta, 128);
  EXPECT_EQ(d.diff.pixel(7, 1)[0], 255);  // marked red
  EXPECT_EQ(d.diff.pixel(3, 4)[0], a.pixel(3, 4)[0] / 3);
  EXPECT_EQ(compareImages(a, gradient(10, 11), 0).fraction, 1.0);
}

TEST(Image, BadFilesAreIoErrors) {
  const std::string dir = test::scratchDir("png_bad");
  EXPECT_THROW(readPng(dir + "/missing.png"), IoError);
  writePng(dir + "/ok.png", gradient(4, 4));
  EXPECT_THROW(encodePng(Image()), IoError);
  std::string bytes = encodePng(gradient(4, 4));
  bytes.resize(bytes.size() / 2);
  FILE* f = std::fopen((dir + "/half.png").c_str(), "wb");
  std::fwrite(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
  EXPECT_THROW(readPng(dir + "/half.png"), IoError);
}

}  // namespace
