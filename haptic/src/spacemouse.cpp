#include "haptic/spacemouse.h"

#include <hidapi/hidapi.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cwchar>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

namespace haptic {

namespace {

int16_t int16At(const uint8_t* p) { return int16_t(uint16_t(p[0]) | uint16_t(uint16_t(p[1]) << 8)); }

double deadbanded(int16_t v, int deadband) { return std::abs(int(v)) <= deadband ? 0.0 : double(v); }

}  // namespace

bool isSpaceMouse(uint16_t vendor, uint16_t product) noexcept {
  // From the product ids 3Dconnexion devices report (as spacenavd lists them).
  static constexpr uint16_t kLogitech[] = {0xc603, 0xc605, 0xc606, 0xc621, 0xc623, 0xc625,
                                           0xc626, 0xc627, 0xc628, 0xc629, 0xc62b, 0xc640};
  static constexpr uint16_t k3dconnexion[] = {0xc62e, 0xc62f, 0xc631, 0xc632, 0xc633, 0xc635, 0xc636, 0xc652};
  if (vendor == kVendorLogitech) {
    for (uint16_t p : kLogitech)
      if (p == product) return true;
  } else if (vendor == kVendor3dconnexion) {
    for (uint16_t p : k3dconnexion)
      if (p == product) return true;
  }
  return false;
}

SpaceMouseReport parseSpaceMouseReport(const uint8_t* report, size_t size, SpaceMouseAxes& axes) noexcept {
  if (!report || size < 1) return SpaceMouseReport::Unknown;
  switch (report[0]) {
    case 1:
      if (size < 7) return SpaceMouseReport::Unknown;
      for (int i = 0; i < 3; ++i) axes.translation[i] = int16At(report + 1 + 2 * i);
      if (size >= 13) {
        for (int i = 0; i < 3; ++i) axes.rotation[i] = int16At(report + 7 + 2 * i);
        return SpaceMouseReport::Motion;
      }
      return SpaceMouseReport::Translation;
    case 2:
      if (size < 7) return SpaceMouseReport::Unknown;
      for (int i = 0; i < 3; ++i) axes.rotation[i] = int16At(report + 1 + 2 * i);
      return SpaceMouseReport::Rotation;
    case 3: {
      if (size < 2) return SpaceMouseReport::Unknown;
      uint32_t buttons = 0;
      for (size_t i = 1; i < size && i <= 4; ++i) buttons |= uint32_t(report[i]) << (8 * (i - 1));
      axes.buttons = buttons;
      return SpaceMouseReport::Buttons;
    }
    default:
      return SpaceMouseReport::Unknown;
  }
}

Vec3 SpaceMouseMotion::linearVelocity(const SpaceMouseAxes& a) const noexcept {
  const int db = params_.deadband;
  return params_.translationSpeed *
         Vec3(deadbanded(a.translation[0], db), -deadbanded(a.translation[2], db), deadbanded(a.translation[1], db));
}

Vec3 SpaceMouseMotion::angularVelocity(const SpaceMouseAxes& a) const noexcept {
  const int db = params_.deadband;
  return params_.rotationSpeed *
         Vec3(deadbanded(a.rotation[0], db), -deadbanded(a.rotation[2], db), deadbanded(a.rotation[1], db));
}

void SpaceMouseMotion::integrate(const SpaceMouseAxes& axes, double dt) noexcept {
  if (!(dt > 0.0) || !std::isfinite(dt)) return;
  pose_.translation += linearVelocity(axes) * dt;
  const Vec3 w = angularVelocity(axes);
  const double degrees = glm::length(w) * dt;
  if (degrees > 0.0) {
    const glm::dquat turn = glm::angleAxis(glm::radians(degrees), w / glm::length(w));
    pose_.rotation = glm::normalize(turn * pose_.rotation);
  }
}

namespace {

class Hidapi final : public HidBackend {
 public:
  bool init() override { return hid_init() == 0; }
  void exit() override { hid_exit(); }
  std::string find(std::string& product) override {
    hid_device_info* list = hid_enumerate(0, 0);
    std::string path;
    for (hid_device_info* d = list; d; d = d->next)
      if (isSpaceMouse(d->vendor_id, d->product_id)) {
        path = d->path ? d->path : "";
        if (d->product_string) product.assign(d->product_string, d->product_string + wcslen(d->product_string));
        break;
      }
    hid_free_enumeration(list);
    return path;
  }
  void* open(const std::string& path) override { return hid_open_path(path.c_str()); }
  int read(void* handle, uint8_t* buffer, size_t size, int timeoutMs) override {
    return hid_read_timeout(static_cast<hid_device*>(handle), buffer, size, timeoutMs);
  }
  void close(void* handle) override { hid_close(static_cast<hid_device*>(handle)); }
};

}  // namespace

std::unique_ptr<HidBackend> hidapiBackend() { return std::make_unique<Hidapi>(); }

SpaceMouseDevice::SpaceMouseDevice(SpaceMouseParams params, std::unique_ptr<HidBackend> backend)
    : params_(params), hid_(std::move(backend)) {
  info_.name = "spacemouse";
  info_.workspaceRadius = 1e6;  // velocity control: unbounded
  info_.nButtons = 2;
  info_.velocityControlled = true;
}

SpaceMouseDevice::~SpaceMouseDevice() { close(); }

void SpaceMouseDevice::setMessage(std::string text) {
  std::lock_guard<std::mutex> lock(messageMutex_);
  message_ = std::move(text);
}

std::string SpaceMouseDevice::message() const {
  std::lock_guard<std::mutex> lock(messageMutex_);
  return message_;
}

bool SpaceMouseDevice::connect() {
  std::string product;
  const std::string path = hid_->find(product);
  if (path.empty()) return false;
  void* h = hid_->open(path);
  if (!h) {
    setMessage("a SpaceMouse is plugged in but cannot be opened (" + path + "): check the udev permissions");
    return false;
  }
  handle_ = h;
  setMessage("SpaceMouse: " + (product.empty() ? path : product));
  return true;
}

DeviceStatus SpaceMouseDevice::open() {
  if (thread_.joinable()) return status_.load();
  if (!hidInitialised_) {
    if (!hid_->init()) {
      setMessage("no SpaceMouse found (hidapi could not start)");
      status_.store(DeviceStatus::NotFound);
      return DeviceStatus::NotFound;
    }
    hidInitialised_ = true;
  }
  const bool found = connect();
  if (!found && message().find("cannot be opened") == std::string::npos) setMessage("no SpaceMouse found");
  status_.store(found ? DeviceStatus::Ok : DeviceStatus::NotFound);
  stop_.store(false);
  thread_ = std::thread([this] { run(); });
  return found ? DeviceStatus::Ok : DeviceStatus::NotFound;
}

void SpaceMouseDevice::run() {
  using Clock = std::chrono::steady_clock;
  SpaceMouseMotion motion(params_);
  SpaceMouseAxes axes;
  auto last = Clock::now();
  auto lastEnumeration = last;
  uint8_t buffer[64];
  while (!stop_.load(std::memory_order_acquire)) {
    if (!handle_) {
      const auto now = Clock::now();
      if (std::chrono::duration<double>(now - lastEnumeration).count() >= params_.replugInterval) {
        lastEnumeration = now;
        if (connect()) {
          axes = SpaceMouseAxes{};
          last = Clock::now();
          status_.store(DeviceStatus::Ok, std::memory_order_release);
          continue;
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      continue;
    }
    const int n = hid_->read(handle_, buffer, sizeof(buffer), 10);
    if (n < 0) {  // unplugged: stop moving, hold the pose, look for it again
      hid_->close(handle_);
      handle_ = nullptr;
      axes = SpaceMouseAxes{};
      buttons_.store(0, std::memory_order_release);
      status_.store(DeviceStatus::Lost, std::memory_order_release);
      setMessage("SpaceMouse unplugged: looking for it");
      lastEnumeration = Clock::now();
      continue;
    }
    if (n > 0) (void)parseSpaceMouseReport(buffer, size_t(n), axes);
    const auto now = Clock::now();
    motion.integrate(axes, std::min(0.1, std::chrono::duration<double>(now - last).count()));
    last = now;
    pose_.store(motion.pose());
    buttons_.store(axes.buttons, std::memory_order_release);
  }
}

DeviceStatus SpaceMouseDevice::read(DeviceState& state) noexcept {
  const DeviceStatus s = status_.load(std::memory_order_acquire);
  if (s != DeviceStatus::Ok) return s;
  state.pose = pose_.load();
  state.buttons = buttons_.load(std::memory_order_acquire);
  return DeviceStatus::Ok;
}

void SpaceMouseDevice::close() {
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
  if (handle_) hid_->close(handle_);
  handle_ = nullptr;
  if (hidInitialised_) hid_->exit();
  hidInitialised_ = false;
  status_.store(DeviceStatus::Closed);
}

}  // namespace haptic
