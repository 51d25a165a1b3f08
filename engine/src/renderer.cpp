#include "engine/renderer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "fragment_meshes.h"
#include "gl_functions.h"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#include <stb/stb_easy_font.h>
#pragma GCC diagnostic pop

namespace engine {

// === Camera and views

namespace {

struct PresetEntry {
  ViewPreset view;
  const char* name;
  double yawDeg, pitchDeg;
};
// LPS: the face looks to -y, the patient's left is +x, up is +z.
constexpr PresetEntry kPresets[] = {
    {ViewPreset::Front, "front", 0.0, 0.0},     {ViewPreset::Back, "back", 180.0, 0.0},
    {ViewPreset::Left, "left", -90.0, 0.0},     {ViewPreset::Right, "right", 90.0, 0.0},
    {ViewPreset::Top, "top", 0.0, 89.9},        {ViewPreset::Bottom, "bottom", 0.0, -89.9},
    {ViewPreset::Iso, "iso", -35.0, 25.0},
};

}  // namespace

std::optional<ViewPreset> viewPresetFromName(const std::string& name) {
  for (const PresetEntry& p : kPresets)
    if (name == p.name) return p.view;
  return std::nullopt;
}

std::string viewPresetName(ViewPreset view) {
  for (const PresetEntry& p : kPresets)
    if (p.view == view) return p.name;
  return "front";
}

std::vector<std::string> viewPresetNames() {
  std::vector<std::string> out;
  for (const PresetEntry& p : kPresets) out.push_back(p.name);
  return out;
}

Vec3 Camera::forward() const {
  const double yaw = glm::radians(yawDeg), pitch = glm::radians(pitchDeg);
  return {std::sin(yaw) * std::cos(pitch), std::cos(yaw) * std::cos(pitch), -std::sin(pitch)};
}

Vec3 Camera::eye() const { return target - forward() * distance; }

Vec3 Camera::up() const {
  const Vec3 f = forward();
  const Vec3 right = glm::normalize(glm::cross(f, Vec3(0.0, 0.0, 1.0)));
  return glm::normalize(glm::cross(right, f));
}

glm::dmat4 Camera::view() const { return glm::lookAt(eye(), target, up()); }

glm::dmat4 Camera::projection(double aspect) const {
  const double nearPlane = std::max(0.01 * distance, 0.1);
  return glm::perspective(glm::radians(fovYDeg), aspect, nearPlane, 20.0 * distance + 1000.0);
}

Camera Camera::framing(const Aabb& box, ViewPreset view) {
  Camera c;
  for (const PresetEntry& p : kPresets)
    if (p.view == view) c.yawDeg = p.yawDeg, c.pitchDeg = p.pitchDeg;
  if (box.empty()) return c;
  c.target = box.center();
  const double radius = std::max(0.5 * glm::length(box.size()), 1e-3);
  c.distance = 1.05 * radius / std::sin(glm::radians(0.5 * c.fovYDeg));
  return c;
}

void Camera::orbit(double dYawDeg, double dPitchDeg) {
  yawDeg = std::remainder(yawDeg + dYawDeg, 360.0);
  pitchDeg = std::clamp(pitchDeg + dPitchDeg, -89.9, 89.9);
}

void Camera::pan(double dxFraction, double dyFraction) {
  const Vec3 f = forward();
  const Vec3 right = glm::normalize(glm::cross(f, Vec3(0.0, 0.0, 1.0)));
  const double viewHeight = 2.0 * distance * std::tan(glm::radians(0.5 * fovYDeg));
  target += (-right * dxFraction + up() * dyFraction) * viewHeight;
}

void Camera::zoom(double factor) {
  if (factor > 0.0 && std::isfinite(factor)) distance = std::clamp(distance / factor, 1.0, 1e5);
}

std::pair<Vec3, Vec3> Camera::ray(double x, double y, int width, int height) const {
  const double aspect = double(width) / std::max(height, 1);
  const double t = std::tan(glm::radians(0.5 * fovYDeg));
  const double nx = 2.0 * (x + 0.5) / width - 1.0, ny = 1.0 - 2.0 * (y + 0.5) / height;
  const Vec3 f = forward();
  const Vec3 right = glm::normalize(glm::cross(f, Vec3(0.0, 0.0, 1.0)));
  return {eye(), glm::normalize(f + right * (nx * t * aspect) + up() * (ny * t))};
}

// === Renderer

namespace {

struct FlatVertex {
  glm::vec3 position;
  glm::vec4 colour;
};

// Overlay triangles built on the CPU each frame: ribbons for lines, squares for points.
class OverlayBuilder {
 public:
  OverlayBuilder(const Vec3& viewDir, const Vec3& right, const Vec3& up) : view_(viewDir), right_(right), up_(up) {}

  void triangle(const Vec3& a, const Vec3& b, const Vec3& c, const glm::vec4& colour) {
    out.push_back({glm::vec3(a), colour});
    out.push_back({glm::vec3(b), colour});
    out.push_back({glm::vec3(c), colour});
  }
  void quad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, const glm::vec4& colour) {
    triangle(a, b, c, colour);
    triangle(a, c, d, colour);
  }
  // A segment of the given width (mm) facing the viewer.
  void segment(const Vec3& a, const Vec3& b, double width, const glm::vec4& colour) {
    Vec3 side = glm::cross(b - a, view_);
    const double len = glm::length(side);
    side = len > 1e-12 ? side * (0.5 * width / len) : right_ * (0.5 * width);
    quad(a - side, b - side, b + side, a + side, colour);
  }
  void polyline(const std::vector<Vec3>& points, bool closed, double width, const glm::vec4& colour) {
    for (size_t i = 0; i + 1 < points.size(); ++i) segment(points[i], points[i + 1], width, colour);
    if (closed && points.size() > 2) segment(points.back(), points.front(), width, colour);
  }
  void marker(const Vec3& p, double size, const glm::vec4& colour) {
    const Vec3 r = right_ * (0.5 * size), u = up_ * (0.5 * size);
    quad(p - r - u, p + r - u, p + r + u, p - r + u, colour);
  }
  void arrow(const Vec3& from, const Vec3& to, double width, const glm::vec4& colour) {
    const Vec3 d = to - from;
    const double len = glm::length(d);
    if (len < 1e-9) return;
    const Vec3 dir = d / len;
    const double head = std::min(0.35 * len, 4.0 * width);
    const Vec3 base = to - dir * head;
    segment(from, base, width, colour);
    Vec3 side = glm::cross(dir, view_);
    if (glm::length(side) < 1e-12) side = right_;
    side = glm::normalize(side) * (1.5 * width);
    triangle(base - side, to, base + side, colour);
  }

  std::vector<FlatVertex> out;

 private:
  Vec3 view_, right_, up_;
};

glm::vec4 rgba(float r, float g, float b, float a = 1.0f) { return {r, g, b, a}; }

std::string readText(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw RenderError("cannot read shader " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

struct Renderer::Impl {
  gl::Functions gl;
  GLuint meshProgram = 0, flatProgram = 0;
  GLuint flatVao = 0, flatVbo = 0;
  std::unique_ptr<FragmentMeshes> meshes;  // after gl: made once the functions are loaded
  DrawReport report;

  GLuint compile(GLenum type, const std::string& source, const std::string& name) {
    const GLuint s = gl.CreateShader(type);
    const char* text = source.c_str();
    gl.ShaderSource(s, 1, &text, nullptr);
    gl.CompileShader(s);
    GLint ok = 0;
    gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[2048] = {};
      gl.GetShaderInfoLog(s, sizeof(log) - 1, nullptr, log);
      gl.DeleteShader(s);
      std::string line(log);
      std::replace(line.begin(), line.end(), '\n', ' ');
      throw RenderError("shader " + name + " does not compile: " + line);
    }
    return s;
  }

  GLuint program(const std::string& dir, const std::string& name) {
    const GLuint vs = compile(GL_VERTEX_SHADER, readText(dir + "/" + name + ".vert"), name + ".vert");
    const GLuint fs = compile(GL_FRAGMENT_SHADER, readText(dir + "/" + name + ".frag"), name + ".frag");
    const GLuint p = gl.CreateProgram();
    gl.AttachShader(p, vs);
    gl.AttachShader(p, fs);
    gl.LinkProgram(p);
    gl.DeleteShader(vs);
    gl.DeleteShader(fs);
    GLint ok = 0;
    gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
      char log[2048] = {};
      gl.GetProgramInfoLog(p, sizeof(log) - 1, nullptr, log);
      gl.DeleteProgram(p);
      throw RenderError("shader program " + name + " does not link: " + std::string(log));
    }
    return p;
  }

  GLint uniform(GLuint p, const char* name) { return gl.GetUniformLocation(p, name); }

  void drawFragments(const SceneSnapshot& scene, const RenderSettings& settings);

  void drawFlat(const std::vector<FlatVertex>& vertices, const glm::mat4& viewProjection) {
    if (vertices.empty()) return;
    gl.UseProgram(flatProgram);
    gl.UniformMatrix4fv(uniform(flatProgram, "uViewProjection"), 1, GL_FALSE, glm::value_ptr(viewProjection));
    gl.BindVertexArray(flatVao);
    gl.BindBuffer(GL_ARRAY_BUFFER, flatVbo);
    gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(vertices.size() * sizeof(FlatVertex)), vertices.data(), GL_STREAM_DRAW);
    gl.DrawArrays(GL_TRIANGLES, 0, GLsizei(vertices.size()));
    gl.BindVertexArray(0);
  }
};

Renderer::Renderer(ProcLoader getProc, const std::string& shaderDir, ProxyParams proxy)
    : impl_(std::make_unique<Impl>()) {
  impl_->gl.load(getProc);
  impl_->meshes = std::make_unique<FragmentMeshes>(impl_->gl, proxy);
  impl_->meshProgram = impl_->program(shaderDir, "mesh");
  impl_->flatProgram = impl_->program(shaderDir, "flat");
  auto& gl = impl_->gl;
  gl.GenVertexArrays(1, &impl_->flatVao);
  gl.BindVertexArray(impl_->flatVao);
  gl.GenBuffers(1, &impl_->flatVbo);
  gl.BindBuffer(GL_ARRAY_BUFFER, impl_->flatVbo);
  gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(FlatVertex), nullptr);
  gl.EnableVertexAttribArray(0);
  gl.VertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, sizeof(FlatVertex),
                         reinterpret_cast<void*>(offsetof(FlatVertex, colour)));
  gl.EnableVertexAttribArray(1);
  gl.BindVertexArray(0);
}

Renderer::~Renderer() {
  impl_->meshes.reset();
  auto& gl = impl_->gl;
  gl.DeleteBuffers(1, &impl_->flatVbo);
  gl.DeleteVertexArrays(1, &impl_->flatVao);
  gl.DeleteProgram(impl_->meshProgram);
  gl.DeleteProgram(impl_->flatProgram);
}

std::string Renderer::defaultShaderDir() { return std::string(SKULLCUT_ASSETS_DIR) + "/shaders"; }

size_t Renderer::uploadedMeshes() const { return impl_->meshes->size(); }

const DrawReport& Renderer::lastDraw() const { return impl_->report; }

size_t Renderer::preparing() const { return impl_->meshes->preparing(); }

// Opaque fragments, pushed back a little so lines drawn on their surface stay visible.
void Renderer::Impl::drawFragments(const SceneSnapshot& scene, const RenderSettings& settings) {
  const bool interactive = settings.detail == MeshDetail::Interactive;
  const SceneSnapshot& drawn = meshes->begin(scene, interactive);
  report = {};
  report.heldPrevious = &drawn != &scene;
  gl.Enable(GL_POLYGON_OFFSET_FILL);
  gl.PolygonOffset(1.0f, 1.0f);
  for (const FragmentState& f : drawn.fragments) {
    if (!f.visible || !f.geometry || f.geometry->mesh().empty()) continue;
    bool isProxy = false;
    const FragmentMeshes::Buffers* b = meshes->choose(*f.geometry, interactive && settings.proxies, isProxy);
    if (!b) {
      report.missing += 1;
      continue;
    }
    const glm::mat4 model(f.pose.matrix());
    const glm::mat3 normalMatrix(glm::mat3_cast(glm::quat(f.pose.rotation)));
    gl.UniformMatrix4fv(uniform(meshProgram, "uModel"), 1, GL_FALSE, glm::value_ptr(model));
    gl.UniformMatrix3fv(uniform(meshProgram, "uNormalMatrix"), 1, GL_FALSE, glm::value_ptr(normalMatrix));
    gl.Uniform3fv(uniform(meshProgram, "uColour"), 1, glm::value_ptr(f.colour));
    gl.Uniform1f(uniform(meshProgram, "uHighlight"), f.id == settings.selected && f.id != 0 ? 1.0f : 0.0f);
    gl.BindVertexArray(b->vao);
    gl.DrawElements(GL_TRIANGLES, b->indexCount, GL_UNSIGNED_INT, nullptr);
    report.fragments += 1;
    report.proxyFragments += isProxy ? 1 : 0;
    report.triangles += size_t(b->indexCount / 3);
  }
  gl.BindVertexArray(0);
  gl.Disable(GL_POLYGON_OFFSET_FILL);
  meshes->end();
}

std::string Renderer::glVersion() const {
  const GLubyte* v = impl_->gl.GetString(GL_VERSION);
  const GLubyte* r = impl_->gl.GetString(GL_RENDERER);
  return std::string(v ? reinterpret_cast<const char*>(v) : "?") + " (" +
         (r ? reinterpret_cast<const char*>(r) : "?") + ")";
}

void Renderer::draw(const SceneSnapshot& scene, const Camera& camera, const Overlay& overlay, int width, int height,
                    const RenderSettings& settings) {
  if (width <= 0 || height <= 0) throw RenderError("cannot draw into " + std::to_string(width) + "x" + std::to_string(height));
  Impl& r = *impl_;
  auto& gl = r.gl;
  gl.Viewport(0, 0, width, height);
  gl.ClearColor(settings.background.x, settings.background.y, settings.background.z, 1.0f);
  gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_LEQUAL);
  gl.DepthMask(GL_TRUE);
  gl.Disable(GL_BLEND);
  gl.Disable(GL_CULL_FACE);

  const double aspect = double(width) / height;
  const glm::mat4 viewProjection(camera.projection(aspect) * camera.view());
  const Vec3 eye = camera.eye(), forward = camera.forward(), up = camera.up();
  const Vec3 right = glm::normalize(glm::cross(forward, up));
  const glm::vec3 keyLight = glm::normalize(glm::vec3(up * 0.8 - forward * 0.6 + right * 0.3));

  gl.UseProgram(r.meshProgram);
  gl.UniformMatrix4fv(r.uniform(r.meshProgram, "uViewProjection"), 1, GL_FALSE, glm::value_ptr(viewProjection));
  gl.Uniform3fv(r.uniform(r.meshProgram, "uEye"), 1, glm::value_ptr(glm::vec3(eye)));
  gl.Uniform3fv(r.uniform(r.meshProgram, "uKeyLight"), 1, glm::value_ptr(keyLight));
  r.drawFragments(scene, settings);

  // Lines on and near the surface: contours, annotations, the blade (depth-tested).
  const double pixelMm = 2.0 * camera.distance * std::tan(glm::radians(0.5 * camera.fovYDeg)) / height;
  OverlayBuilder lines(forward, right, up);
  if (overlay.annotations)
    for (const Annotation& a : scene.annotations)
      lines.polyline(a.points, a.closed, 3.0 * pixelMm, glm::vec4(a.colour, 1.0f));
  lines.polyline(overlay.tracedContour, false, 3.0 * pixelMm, rgba(1.0f, 0.85f, 0.1f));
  if (overlay.blade) {
    const BladeOverlay& b = *overlay.blade;
    const Vec3 dir = glm::length(b.direction) > 0 ? glm::normalize(b.direction) : Vec3(0.0, 0.0, -1.0);
    lines.segment(b.tip - dir * b.length, b.tip, 5.0 * pixelMm, rgba(0.78f, 0.8f, 0.85f));
    lines.marker(b.tip, 7.0 * pixelMm, rgba(1.0f, 0.2f, 0.2f));
  }
  r.drawFlat(lines.out, viewProjection);

  // Contacts and force arrows: always on top, they show what happens inside the bone.
  OverlayBuilder contacts(forward, right, up);
  for (const ContactOverlay& c : overlay.contacts) {
    contacts.marker(c.point, 6.0 * pixelMm, rgba(1.0f, 0.15f, 0.1f));
    contacts.arrow(c.point, c.point + c.force * overlay.newtonsToMm, 2.5 * pixelMm, rgba(1.0f, 0.9f, 0.2f));
  }
  gl.Disable(GL_DEPTH_TEST);
  r.drawFlat(contacts.out, viewProjection);
  gl.Enable(GL_DEPTH_TEST);

  // The transparent cutting plane: blended, depth-tested, not written to depth.
  for (const PlaneOverlay& p : overlay.planes) {
    if (!(glm::length(p.normal) > 0.0)) continue;
    const Vec3 n = glm::normalize(p.normal);
    const Vec3 helper = std::abs(n.z) < 0.9 ? Vec3(0.0, 0.0, 1.0) : Vec3(1.0, 0.0, 0.0);
    const Vec3 u = glm::normalize(glm::cross(n, helper)) * p.halfSize, v = glm::normalize(glm::cross(n, u)) * p.halfSize;
    OverlayBuilder plane(forward, right, up);
    plane.quad(p.point - u - v, p.point + u - v, p.point + u + v, p.point - u + v, p.colour);
    const glm::vec4 edge(p.colour.x, p.colour.y, p.colour.z, std::min(1.0f, p.colour.w * 2.5f));
    plane.polyline({p.point - u - v, p.point + u - v, p.point + u + v, p.point - u + v}, true, 2.0 * pixelMm, edge);
    plane.arrow(p.point, p.point + n * (0.25 * p.halfSize), 2.0 * pixelMm, edge);
    gl.Enable(GL_BLEND);
    gl.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    gl.DepthMask(GL_FALSE);
    r.drawFlat(plane.out, viewProjection);
    gl.DepthMask(GL_TRUE);
    gl.Disable(GL_BLEND);
  }

  // Screen-space marks in pixels (y down): the scale bar and the axes.
  const glm::mat4 pixels = glm::ortho(0.0f, float(width), float(height), 0.0f, -1.0f, 1.0f);
  OverlayBuilder hud(Vec3(0.0, 0.0, -1.0), Vec3(1.0, 0.0, 0.0), Vec3(0.0, 1.0, 0.0));
  auto text = [&](float x, float y, const std::string& s, float scale, const glm::vec4& colour) {
    std::vector<char> buffer(s.size() * 300 + 64);
    std::string copy = s;
    unsigned char c[4] = {255, 255, 255, 255};
    const int quads = stb_easy_font_print(0.0f, 0.0f, copy.data(), c, buffer.data(), int(buffer.size()));
    for (int q = 0; q < quads; ++q) {
      Vec3 corner[4];
      for (int k = 0; k < 4; ++k) {
        float xy[2];
        std::memcpy(xy, buffer.data() + (q * 4 + k) * 16, sizeof(xy));
        corner[k] = Vec3(x + xy[0] * scale, y + xy[1] * scale, 0.0);
      }
      hud.quad(corner[0], corner[1], corner[2], corner[3], colour);
    }
  };
  const float fontScale = height >= 600 ? 2.0f : 1.5f;
  if (overlay.scaleBar) {
    const double mmPerPixel = pixelMm;
    double bar = 1.0;
    for (double candidate : {1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0})
      if (candidate / mmPerPixel <= 0.22 * width) bar = candidate;
    const double barPx = bar / mmPerPixel;
    const double x0 = 20.0, y0 = height - 24.0 - overlay.hudInsetBottom;
    const glm::vec4 white = rgba(0.95f, 0.95f, 0.95f);
    hud.quad({x0, y0, 0}, {x0 + barPx, y0, 0}, {x0 + barPx, y0 + 4, 0}, {x0, y0 + 4, 0}, white);
    hud.quad({x0, y0 - 8, 0}, {x0 + 2, y0 - 8, 0}, {x0 + 2, y0 + 4, 0}, {x0, y0 + 4, 0}, white);
    hud.quad({x0 + barPx - 2, y0 - 8, 0}, {x0 + barPx, y0 - 8, 0}, {x0 + barPx, y0 + 4, 0}, {x0 + barPx - 2, y0 + 4, 0}, white);
    char label[32];
    std::snprintf(label, sizeof(label), "%g mm", bar);
    text(float(x0), float(y0 - 12 - 7 * fontScale), label, fontScale, white);
  }
  if (overlay.axes) {
    const double size = 0.06 * std::min(width, height) + 10.0;
    const Vec3 origin(width - size - 24.0, height - size - 24.0 - overlay.hudInsetBottom, 0.0);
    const glm::dmat4 view = camera.view();
    const char* names[3] = {"X", "Y", "Z"};
    const glm::vec4 colours[3] = {rgba(0.95f, 0.3f, 0.3f), rgba(0.35f, 0.85f, 0.35f), rgba(0.4f, 0.55f, 1.0f)};
    for (int a = 0; a < 3; ++a) {
      Vec3 axis(0.0);
      axis[a] = 1.0;
      const glm::dvec4 e = view * glm::dvec4(axis, 0.0);  // eye space: x right, y up
      const Vec3 tip = origin + Vec3(e.x, -e.y, 0.0) * size;
      hud.arrow(origin, tip, 3.0, colours[a]);
      text(float(tip.x + 4.0), float(tip.y - 6.0), names[a], fontScale, colours[a]);
    }
  }
  gl.Disable(GL_DEPTH_TEST);
  gl.Enable(GL_BLEND);
  gl.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  r.drawFlat(hud.out, pixels);
  gl.Disable(GL_BLEND);
  gl.Enable(GL_DEPTH_TEST);
  gl.UseProgram(0);

  const GLenum error = gl.GetError();
  if (error != GL_NO_ERROR) throw RenderError("OpenGL error " + std::to_string(error) + " while drawing");
}

Image Renderer::readPixels(int width, int height) {
  auto& gl = impl_->gl;
  Image bottomUp(width, height);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.Finish();
  gl.ReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, bottomUp.rgba.data());
  Image image(width, height);
  const size_t row = size_t(width) * 4;
  for (int y = 0; y < height; ++y)
    std::memcpy(image.rgba.data() + size_t(y) * row, bottomUp.rgba.data() + size_t(height - 1 - y) * row, row);
  for (size_t i = 3; i < image.rgba.size(); i += 4) image.rgba[i] = 255;
  return image;
}

}  // namespace engine
