#include "engine/renderer.h"

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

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

// === Level of detail (MeshDetail::Interactive)

// Draws interactively until the background has made and the renderer uploaded every mesh. The loop is
// bounded by a count, not by a clock; a draw never waits for the worker, so several are needed.
void drawUntilPrepared(Renderer& renderer, const SceneSnapshot& s, const Camera& c) {
  RenderSettings interactive;
  interactive.detail = MeshDetail::Interactive;
  for (int i = 0; i < 6000; ++i) {
    renderer.draw(s, c, {}, kW, kH, interactive);
    const DrawReport& r = renderer.lastDraw();
    if (renderer.preparing() == 0 && r.proxyFragments == 0 && r.fragments > 0) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  FAIL() << "the meshes were never prepared";
}

// The phantom (about 0.45M triangles, over ProxyParams::minTriangles) gets a proxy of a tenth or less of
// its triangles; drawn at rest, the proxy's image is within a few per cent of the bone's pixels of the
// full mesh's, at the golden tests' tolerance, and the full mesh in its cache order draws the very image
// MeshDetail::Full draws.
TEST_F(RendererTest, TheProxyHasFarFewerTrianglesAndAtRestLooksLikeTheFullMesh) {
  REQUIRE_OSMESA();
  OffscreenContext context(kW, kH);
  Renderer renderer(&OffscreenContext::procAddress);
  const SceneSnapshot s = scene();
  drawUntilPrepared(renderer, s, front());
  RenderSettings full;
  full.detail = MeshDetail::Interactive;
  renderer.draw(s, front(), {}, kW, kH, full);
  const Image fullImage = renderer.readPixels(kW, kH);
  EXPECT_EQ(renderer.lastDraw().triangles, phantom_->mesh().nTriangles());
  RenderSettings proxy = full;
  proxy.proxies = true;
  renderer.draw(s, front(), {}, kW, kH, proxy);
  const Image proxyImage = renderer.readPixels(kW, kH);
  ASSERT_EQ(renderer.lastDraw().proxyFragments, 1u);
  const size_t proxyTriangles = renderer.lastDraw().triangles;
  std::printf("phantom %zu triangles, proxy %zu\n", phantom_->mesh().nTriangles(), proxyTriangles);
  EXPECT_LT(proxyTriangles, phantom_->mesh().nTriangles() / 4);

  size_t bone = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      if (std::memcmp(fullImage.pixel(x, y), fullImage.pixel(0, 0), 3) != 0) bone += 1;
  ASSERT_GT(bone, size_t(kW * kH / 10));
  const ImageDifference d = compareImages(fullImage, proxyImage, 12);
  std::printf("proxy at rest: %zu of %zu bone pixels differ by more than 12\n", d.differingPixels, bone);
  EXPECT_GT(compareImages(fullImage, proxyImage, 0).differingPixels, 0u);  // it is another mesh
  EXPECT_LT(double(d.differingPixels) / double(bone), 0.05);
  // The interactive full mesh (cache order) against the still one (the mesh's order).
  EXPECT_LE(compareImages(fullImage, draw(s, front()), 12).fraction, 0.002);
}

// Images, screenshots and the render verb draw MeshDetail::Full (the default): the full mesh, even on a
// renderer whose proxies are made and even when proxies are asked for.
TEST_F(RendererTest, RenderingAtFullDetailNeverDrawsAProxy) {
  REQUIRE_OSMESA();
  EXPECT_EQ(RenderSettings{}.detail, MeshDetail::Full);
  EXPECT_FALSE(RenderSettings{}.proxies);
  OffscreenContext context(kW, kH);
  Renderer renderer(&OffscreenContext::procAddress);
  const SceneSnapshot s = scene();
  drawUntilPrepared(renderer, s, front());
  RenderSettings still;
  still.proxies = true;
  renderer.draw(s, front(), {}, kW, kH, still);
  EXPECT_EQ(renderer.lastDraw().proxyFragments, 0u);
  EXPECT_EQ(renderer.lastDraw().triangles, phantom_->mesh().nTriangles());
  const Image image = renderer.readPixels(kW, kH);  // before draw() makes a context of its own current
  EXPECT_LE(compareImages(image, draw(s, front()), 12).fraction, 0.002);
}

// A fragment new to an interactive renderer is not waited for: while its meshes are being made the last
// scene drawn whole stays in view (after a cut the bone does not blink), and a Full draw of the same
// scene uploads it at once.
TEST_F(RendererTest, AnInteractiveDrawNeverWaitsForANewFragment) {
  REQUIRE_OSMESA();
  OffscreenContext context(kW, kH);
  Renderer renderer(&OffscreenContext::procAddress);
  SceneSnapshot boxOnly;
  FragmentState box;
  box.id = 2;
  box.geometry = FragmentGeometry::make(test::box(Vec3(-20.0), Vec3(20.0)));
  boxOnly.fragments.push_back(box);
  drawUntilPrepared(renderer, boxOnly, front());
  EXPECT_FALSE(renderer.lastDraw().heldPrevious);
  // The phantom's meshes take the worker a good part of a second; the draw returns at once.
  SceneSnapshot withPhantom = scene();
  withPhantom.fragments.push_back(box);
  RenderSettings interactive;
  interactive.detail = MeshDetail::Interactive;
  renderer.draw(withPhantom, front(), {}, kW, kH, interactive);
  EXPECT_TRUE(renderer.lastDraw().heldPrevious);
  EXPECT_EQ(renderer.lastDraw().fragments, 1u);  // the box, as before
  EXPECT_GT(renderer.preparing(), 0u);
  renderer.draw(withPhantom, front(), {}, kW, kH);  // Full: both, now
  EXPECT_EQ(renderer.lastDraw().fragments, 2u);
  EXPECT_EQ(renderer.lastDraw().triangles, phantom_->mesh().nTriangles() + 12);
  drawUntilPrepared(renderer, withPhantom, front());
  EXPECT_EQ(renderer.lastDraw().fragments, 2u);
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
