// Tests of engine/src/volume_threshold.cpp: Otsu's bone threshold on the real CT skull (whose bone is at
// 2.9, the file's name), on a copy scaled, offset and noisy as a cone-beam CT's grey values are, and on a
// CT in HU with padding outside its field of view.

#include "engine/volume_threshold.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "engine/error.h"
#include "engine/volume_io.h"
#include "test_support.h"

namespace {

const engine::Volume& skull() {
  static const engine::Volume v = engine::readVolume(test::skullCtPath());
  return v;
}

}  // namespace

// CGAL names the file for its bone iso value, 2.9; the bone range asked of the threshold is 2.5 to 3.5.
TEST(VolumeThreshold, OtsuOnTheRealSkullLandsInTheBoneRange) {
  const engine::BoneThreshold t = engine::otsuBoneThreshold(skull());
  std::printf("skull: background | body %.3f, tissue | bone %.3f (means %.3f | %.3f), %zu bone voxels of %zu\n",
              t.background, t.iso, t.tissueMean, t.boneMean, t.boneVoxels, t.bodyVoxels);
  EXPECT_GE(t.iso, 2.5);
  EXPECT_LE(t.iso, 3.5);
  EXPECT_LT(t.background, t.iso);
  EXPECT_LT(t.tissueMean, t.iso);
  EXPECT_GT(t.boneMean, t.iso);
}

// A cone-beam scanner's grey values: an unknown gain and offset, noise. The threshold found maps back into
// the bone range, and lands within a few histogram bins of the scaled CT threshold.
TEST(VolumeThreshold, OtsuOnAScaledOffsetNoisyCopyAsACbctLandsInTheBoneRange) {
  const double gain = 310.0, offset = -400.0;
  engine::Volume cbct = skull();
  std::mt19937 rng(36);
  std::normal_distribution<float> noise(0.0f, 15.0f);
  for (float& x : cbct.values) x = float(x * gain + offset) + noise(rng);
  const engine::BoneThreshold t = engine::otsuBoneThreshold(cbct);
  const double back = (t.iso - offset) / gain;
  const double ct = engine::otsuBoneThreshold(skull()).iso;
  std::printf("cbct copy: threshold %.1f grey, back in CT units %.3f (CT's own %.3f)\n", t.iso, back, ct);
  EXPECT_GE(back, 2.5);
  EXPECT_LE(back, 3.5);
  EXPECT_NEAR(back, ct, 0.1);
}

// A CT in HU whose corners outside the reconstructed circle hold -3024 (the padding value): the padding is
// left out, so the splits still fall between air and body, then tissue and bone.
TEST(VolumeThreshold, PaddingOutsideTheFieldOfViewIsLeftOut) {
  engine::Volume hu = skull();
  for (int k = 0; k < hu.nz; ++k) {
    for (int j = 0; j < hu.ny; ++j) {
      for (int i = 0; i < hu.nx; ++i) {
        float& x = hu.values[hu.index(i, j, k)];
        const double r = std::hypot(i - 31.5, j - 31.5);
        x = r > 34.0 ? -3024.0f : x * 300.0f - 1024.0f;
      }
    }
  }
  const engine::BoneThreshold t = engine::otsuBoneThreshold(hu);
  std::printf("HU with padding: background %.0f HU, bone %.0f HU (= %.3f in CT units)\n", t.background, t.iso,
              (t.iso + 1024.0) / 300.0);
  EXPECT_GE((t.iso + 1024.0) / 300.0, 2.5);
  EXPECT_LE((t.iso + 1024.0) / 300.0, 3.5);
}

TEST(VolumeThreshold, AUniformVolumeIsRefused) {
  engine::Volume v;
  v.nx = v.ny = v.nz = 2;
  v.values.assign(8, 5.0f);
  EXPECT_THROW(engine::otsuBoneThreshold(v), engine::GeometryError);
}
