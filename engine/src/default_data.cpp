#include "engine/default_data.h"

#include <unistd.h>
#include <zlib.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "engine/error.h"
#include "engine/file_write.h"
#include "engine/isosurface.h"
#include "engine/mesh_io.h"
#include "engine/phantom.h"
#include "engine/volume_io.h"

namespace engine {

namespace fs = std::filesystem;

namespace {

constexpr const char* kSkullMember = "data/images/skull_2.9.inr";
// Bump when the mesher changes, so stale caches are not reused.
constexpr const char* kMesherVersion = "mc1";

std::string tarballPath() {
  const char* env = std::getenv("SKULLCUT_CGAL_DATA");
  return env && *env ? env : SKULLCUT_CGAL_DATA_TARBALL;
}

}  // namespace

std::string cacheDir() {
  fs::path dir;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) {
    dir = fs::path(xdg) / "skullcut";
  } else if (const char* home = std::getenv("HOME"); home && *home) {
    dir = fs::path(home) / ".cache" / "skullcut";
  } else {
    dir = fs::temp_directory_path() / "skullcut-cache";
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError(dir.string(), "cannot create the cache folder: " + ec.message());
  return dir.string();
}

std::string readTarGzMember(const std::string& archive, const std::string& member) {
  gzFile f = gzopen(archive.c_str(), "rb");
  if (!f) throw IoError(archive, "cannot open the archive");
  struct Closer {
    gzFile f;
    ~Closer() { gzclose(f); }
  } closer{f};
  gzbuffer(f, 1 << 20);
  char header[512];
  std::string skip(1 << 16, '\0');
  while (true) {
    const int got = gzread(f, header, sizeof header);
    if (got != int(sizeof header)) break;
    if (header[0] == '\0') break;  // end-of-archive block
    // ustar: name [0, 100), size in octal [124, 136), prefix [345, 500).
    std::string name(header, strnlen(header, 100));
    if (std::memcmp(header + 257, "ustar", 5) == 0 && header[345] != '\0')
      name = std::string(header + 345, strnlen(header + 345, 155)) + "/" + name;
    uint64_t size = 0;
    for (int i = 124; i < 136 && header[i] >= '0' && header[i] <= '7'; ++i) size = size * 8 + uint64_t(header[i] - '0');
    const uint64_t padded = (size + 511) / 512 * 512;
    if (name == member || (name.size() > 2 && name.compare(0, 2, "./") == 0 && name.substr(2) == member)) {
      std::string data(size, '\0');
      if (gzread(f, data.data(), unsigned(size)) != int(size)) throw IoError(archive, member + " is truncated");
      return data;
    }
    for (uint64_t left = padded; left > 0;) {
      const unsigned n = unsigned(std::min<uint64_t>(left, skip.size()));
      if (gzread(f, skip.data(), n) != int(n)) throw IoError(archive, "the archive is truncated");
      left -= n;
    }
  }
  throw IoError(archive, "has no member " + member);
}

std::string defaultSkullCtPath() {
  const fs::path cached = fs::path(cacheDir()) / "skull_2.9.inr";
  if (fs::exists(cached)) return cached.string();
  const std::string archive = tarballPath();
  if (!fs::exists(archive))
    throw IoError(archive, "missing: the default skull comes from libcgal-demo (apt-get install libcgal-demo)");
  writeFileAtomically(cached.string(), readTarGzMember(archive, kSkullMember));
  return cached.string();
}

TriMesh defaultSkullMesh() {
  const fs::path cached = fs::path(cacheDir()) / (std::string("skull_2.9-") + kMesherVersion + "-x" +
                                                  std::to_string(kDefaultSkullUpsampling) + ".off");
  if (fs::exists(cached)) {
    try {
      return readMesh(cached.string());
    } catch (const IoError&) {
      fs::remove(cached);  // a damaged cache is rebuilt below
    }
  }
  const Volume ct = readVolume(defaultSkullCtPath());
  const int f = kDefaultSkullUpsampling;
  const Volume fine = resampleTrilinear(ct, (ct.nx - 1) * f + 1, (ct.ny - 1) * f + 1, (ct.nz - 1) * f + 1);
  TriMesh mesh = extractIsosurface(fine, {kDefaultSkullIso, 2});
  writeMesh(mesh, cached.string(), MeshFormat::Off);
  return mesh;
}

bool isNamedInput(const std::string& name) { return name == "skull" || name == "skull-ct" || name == "phantom"; }

TriMesh loadMeshInput(const std::string& nameOrPath) {
  if (!fs::exists(nameOrPath)) {
    if (nameOrPath == "skull") return defaultSkullMesh();
    if (nameOrPath == "phantom") return skullPhantom();
  }
  return readMesh(nameOrPath);
}

Volume loadVolumeInput(const std::string& nameOrPath) {
  if (!fs::exists(nameOrPath)) {
    if (nameOrPath == "skull-ct" || nameOrPath == "skull") return readVolume(defaultSkullCtPath());
    if (nameOrPath == "phantom") return skullPhantomVolume();
  }
  return readVolume(nameOrPath);
}

}  // namespace engine
