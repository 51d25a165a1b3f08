#include "engine/renderer.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "engine/offscreen_context.h"
#include "engine/phantom.h"
#include "test_shapes.h"
#include "test_support.h"

namespace {

using namespace engine;
namespace fs = std::filesystem;

constexpr int kW = 320, kH = 240;

// The VTK way: a missing OSMesa is a skip, not a pass (a failure under SKULLCUT_NO_SKIP).
#define REQUIRE_OSMESA()                                          \
  try {                                                           \
    OffscreenContext probe(16, 16);                               \
  } catch (const RenderError& e) {                                \
    SKULLCUT_SKIP() << "no OSMesa 3.3 core context: " << e.what(); \
  }

class RendererTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { phantom_ = FragmentGeometry::make(skullPhantom()); }
  static std::shared_ptr<const FragmentGeometry> phantom_;

  SceneSnapshot scene(glm::vec3 colour = {0.9f, 0.2f, 0.2f}) const {
    SceneSnapshot s;
    FragmentState f;
    f.id = 1;
    f.name = "phantom";
    f.geometry = phantom_;
    f.colour = colour;
    s.fragments.push_back(f);
    return s;
  }
  Image draw(const SceneSnapshot& s, const Camera& c, const Overlay& o = {}, const RenderSettings& r = {},
             const std::string& shaders = Renderer::defaultShaderDir()) {
    OffscreenContext context(kW, kH);
    Renderer renderer(&OffscreenContext::procAddress, shaders);
    renderer.draw(s, c, o, kW, kH, r);
    return renderer.readPixels(kW, kH);
  }
  Camera front() const { return Camera::framing(phantom_->bounds(), ViewPreset::Front); }
};
std::shared_ptr<const FragmentGeometry> RendererTest::phantom_;

TEST_F(RendererTest, DrawsTheFragmentInItsColourOverTheBackground) {
  REQUIRE_OSMESA();
  const Image image = draw(scene(), front());
  ASSERT_EQ(image.width, kW);
  // The centre of the view is bone lit in red: red well above green and blue.
  const uint8_t* c = image.pixel(kW / 2, kH / 2 - 20);
  EXPECT_GT(int(c[0]), int(c[1]) + 40);
  EXPECT_GT(int(c[0]), int(c[2]) + 40);
  // A corner is the background colour, (0.11, 0.12, 0.14) in 8 bits.
  const uint8_t* corner = image.pixel(2, 2);
  EXPECT_NEAR(corner[0], 28, 1);
  EXPECT_NEAR(corner[1], 31, 1);
  EXPECT_NEAR(corner[2], 36, 1);
}

TEST_F(RendererTest, RowsComeTopFirstAndThePoseMovesTheFragment) {
  REQUIRE_OSMESA();
  // A box lifted above the camera target shows in the upper half of the image only.
  SceneSnapshot s;
  FragmentState f;
  f.id = 1;
  f.geometry = FragmentGeometry::make(test::box(Vec3(-5.0), Vec3(5.0)));
  f.pose = Pose::translationBy({0.0, 0.0, 30.0});
  f.colour = {1.0f, 1.0f, 1.0f};
  s.fragments.push_back(f);
  Camera c;
  c.target = Vec3(0.0);
  c.distance = 200.0;
  Overlay none;
  none.axes = none.scaleBar = false;
  const Image image = draw(s, c, none);
  size_t top = 0, bottom = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      if (image.pixel(x, y)[0] > 100) (y < kH / 2 ? top : bottom) += 1;
  EXPECT_GT(top, 100u);
  EXPECT_EQ(bottom, 0u);
}

TEST_F(RendererTest, TheSameSceneDrawsTheSamePixels) {
  REQUIRE_OSMESA();
  const Image a = draw(scene(), front()), b = draw(scene(), front());
  EXPECT_EQ(a.rgba, b.rgba);
}

TEST_F(RendererTest, SelectionPlaneAndContactsChangeWhatIsDrawn) {
  REQUIRE_OSMESA();
  const Image plain = draw(scene(), front());
  RenderSettings selected;
  selected.selected = 1;
  EXPECT_GT(compareImages(plain, draw(scene(), front(), {}, selected), 8).differingPixels, 1000u);
  Overlay plane;
  plane.planes.push_back({phantom_->bounds().center(), {0.0, -1.0, 0.2}, 1000.0});  // facing the camera, filling the view
  const Image withPlane = draw(scene(), front(), plane);
  // The transparent plane tints the background blue where it covers it.
  const uint8_t* bg = plain.pixel(5, 5);
  const uint8_t* tinted = withPlane.pixel(5, 5);
  EXPECT_GT(int(tinted[2]), int(bg[2]) + 20);
  Overlay contact;
  contact.contacts.push_back({phantom_->bounds().center(), {2.0, 0.0, 0.0}});
  EXPECT_GT(compareImages(plain, draw(scene(), front(), contact), 8).differingPixels, 50u);
}

// The golden-image comparison must notice what a regression would look like: a changed shader or a
// moved camera. Tolerance as in the golden tests (the demo golden images in tests/app/plan_test.cpp).
TEST_F(RendererTest, ADeliberateShaderOrCameraChangeFailsTheImageComparison) {
  REQUIRE_OSMESA();
  constexpr int kTolerance = 12;
  constexpr double kMaxFraction = 0.002;
  const Image reference = draw(scene(), front());
  EXPECT_LE(compareImages(reference, draw(scene(), front()), kTolerance).fraction, kMaxFraction);

  Camera turned = front();
  turned.orbit(2.0, 0.0);
  EXPECT_GT(compareImages(reference, draw(scene(), turned), kTolerance).fraction, kMaxFraction);

  // The same shaders with the key light turned down.
  const std::string dir = test::scratchDir("changed_shaders");
  for (const char* name : {"mesh.vert", "mesh.frag", "flat.vert", "flat.frag"})
    fs::copy_file(Renderer::defaultShaderDir() + "/" + name, dir + "/" + name, fs::copy_options::overwrite_existing);
  std::stringstream ss;
  ss << std::ifstream(dir + "/mesh.frag").rdbuf();
  std::string frag = ss.str();
  const size_t at = frag.find("0.38 * key");
  ASSERT_NE(at, std::string::npos) << "the test edits the key light term of mesh.frag";
  frag.replace(at, 4, "0.10");
  std::ofstream(dir + "/mesh.frag") << frag;
  EXPECT_GT(compareImages(reference, draw(scene(), front(), {}, {}, dir), kTolerance).fraction, kMaxFraction);
}

TEST_F(RendererTest, AShaderThatDoesNotCompileIsARenderErrorWithTheLog) {
  REQUIRE_OSMESA();
  const std::string dir = test::scratchDir("broken_shaders");
  for (const char* name : {"mesh.vert", "flat.vert", "flat.frag"})
    fs::copy_file(Renderer::defaultShaderDir() + "/" + name, dir + "/" + name, fs::copy_options::overwrite_existing);
  std::ofstream(dir + "/mesh.frag") << "#version 330 core\nout vec4 c;\nvoid main() { c = undefinedThing; }\n";
  OffscreenContext context(kW, kH);
  try {
    Renderer renderer(&OffscreenContext::procAddress, dir);
    FAIL() << "a broken shader was accepted";
  } catch (const RenderError& e) {
    EXPECT_NE(std::string(e.what()).find("mesh.frag"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("undefinedThing"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Renderer(&OffscreenContext::procAddress, dir + "/missing"), RenderError);
}

TEST_F(RendererTest, UploadsOncePerGeometryAndDropsWhatIsNoLongerDrawn) {
  REQUIRE_OSMESA();
  OffscreenContext context(kW, kH);
  Renderer renderer(&OffscreenContext::procAddress);
  SceneSnapshot s = scene();
  FragmentState second = s.fragments[0];
  second.id = 2;
  second.pose = Pose::translationBy({200.0, 0.0, 0.0});  // the same geometry, placed twice
  s.fragments.push_back(second);
  renderer.draw(s, front(), {}, kW, kH);
  EXPECT_EQ(renderer.uploadedMeshes(), 1u);
  SceneSnapshot other;
  FragmentState box;
  box.id = 3;
  box.geometry = FragmentGeometry::make(test::box(Vec3(0.0), Vec3(10.0)));
  other.fragments.push_back(box);
  renderer.draw(other, front(), {}, kW, kH);
  EXPECT_EQ(renderer.uploadedMeshes(), 1u);  // the phantom's upload was dropped
  EXPECT_THROW(renderer.draw(other, front(), {}, 0, kH), RenderError);
}

TEST(Camera, PresetsLookWhereTheirNamesSay) {
  Aabb box;
  box.extend(Vec3(-10.0));
  box.extend(Vec3(10.0));
  const Camera front = Camera::framing(box, ViewPreset::Front);
  EXPECT_LT(front.eye().y, -10.0);  // in front of the face (-y in the CT's LPS frame)
  EXPECT_NEAR(front.up().z, 1.0, 1e-12);
  EXPECT_GT(Camera::framing(box, ViewPreset::Left).eye().x, 10.0);  // on the patient's left (+x)
  EXPECT_GT(Camera::framing(box, ViewPreset::Top).eye().z, 10.0);
  for (const std::string& name : viewPresetNames()) EXPECT_EQ(viewPresetName(*viewPresetFromName(name)), name);
  EXPECT_FALSE(viewPresetFromName("sideways").has_value());
  // The ray through the centre pixel goes to the target.
  const auto [origin, dir] = front.ray(kW / 2.0 - 0.5, kH / 2.0 - 0.5, kW, kH);
  const Vec3 toTarget = glm::normalize(front.target - origin);
  EXPECT_NEAR(glm::dot(dir, toTarget), 1.0, 1e-12);
}

}  // namespace
