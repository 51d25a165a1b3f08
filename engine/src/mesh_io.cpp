#include "engine/mesh_io.h"

#include "engine/file_write.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <filesystem>

#include <glm/geometric.hpp>

#include "mesh_io_internal.h"

namespace engine {

namespace {

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

// The whole file, mapped read-only (or read, where mapping fails), or IoError. Only regular files: no FIFOs or
// devices that could block or never end. Mapping saves the copy and the zero-fill of a 50 MB buffer.
class FileBytes {
 public:
  explicit FileBytes(const std::string& path) {
    int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) io::fail(path, std::string("cannot open: ") + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd);
      io::fail(path, "not a regular file");
    }
    size_ = size_t(st.st_size);
    if (size_ == 0) {
      ::close(fd);
      return;
    }
    void* p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
    if (p != MAP_FAILED) {
      map_ = static_cast<const char*>(p);
      ::close(fd);
      return;
    }
    try {
      copy_.resize(size_);
    } catch (const std::bad_alloc&) {
      ::close(fd);
      io::fail(path, "file too large to read (" + std::to_string(size_) + " bytes)");
    }
    size_t done = 0;
    while (done < size_) {
      ssize_t n = ::read(fd, copy_.data() + done, size_ - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        const int e = errno;
        ::close(fd);
        io::fail(path, n == 0 ? "file shrank while being read" : std::string("read failed: ") + std::strerror(e));
      }
      done += size_t(n);
    }
    ::close(fd);
  }
  ~FileBytes() {
    if (map_) ::munmap(const_cast<char*>(map_), size_);
  }
  FileBytes(const FileBytes&) = delete;
  FileBytes& operator=(const FileBytes&) = delete;

  std::string_view bytes() const { return map_ ? std::string_view(map_, size_) : std::string_view(copy_); }

 private:
  const char* map_ = nullptr;
  size_t size_ = 0;
  std::string copy_;
};

}  // namespace

MeshFormat meshFormatFromPath(const std::string& path) {
  const std::string ext = lowerExtension(path);
  if (ext == ".stl") return MeshFormat::Stl;
  if (ext == ".obj") return MeshFormat::Obj;
  if (ext == ".ply") return MeshFormat::Ply;
  if (ext == ".off") return MeshFormat::Off;
  if (ext == ".gltf") return MeshFormat::Gltf;
  if (ext == ".glb") return MeshFormat::Glb;
  io::fail(path, "unknown mesh format '" + io::excerpt(ext) + "' (known: .stl .obj .ply .off .gltf .glb)");
}

MeshFormat parseMeshFormat(const std::string& name) {
  static const MeshFormat all[] = {MeshFormat::Stl,      MeshFormat::StlAscii, MeshFormat::Obj,  MeshFormat::Ply,
                                   MeshFormat::PlyAscii, MeshFormat::Off,      MeshFormat::Gltf, MeshFormat::Glb};
  for (MeshFormat f : all)
    if (meshFormatName(f) == name) return f;
  io::fail(io::excerpt(name), "unknown mesh format (known: stl stl-ascii obj ply ply-ascii off gltf glb)");
}

std::string meshFormatName(MeshFormat format) {
  switch (format) {
    case MeshFormat::Stl: return "stl";
    case MeshFormat::StlAscii: return "stl-ascii";
    case MeshFormat::Obj: return "obj";
    case MeshFormat::Ply: return "ply";
    case MeshFormat::PlyAscii: return "ply-ascii";
    case MeshFormat::Off: return "off";
    case MeshFormat::Gltf: return "gltf";
    case MeshFormat::Glb: return "glb";
  }
  return "?";
}

std::string meshFormatExtension(MeshFormat format) {
  switch (format) {
    case MeshFormat::Stl:
    case MeshFormat::StlAscii: return ".stl";
    case MeshFormat::Obj: return ".obj";
    case MeshFormat::Ply:
    case MeshFormat::PlyAscii: return ".ply";
    case MeshFormat::Off: return ".off";
    case MeshFormat::Gltf: return ".gltf";
    case MeshFormat::Glb: return ".glb";
  }
  return "";
}

static TriMesh readBytes(std::string_view bytes, MeshFormat format, const std::string& name, const std::string& baseDir,
                         bool allowFiles) {
  if (bytes.empty()) io::fail(name, "empty file");
  TriMesh mesh;
  switch (format) {
    case MeshFormat::Stl:
    case MeshFormat::StlAscii: mesh = io::readStl(bytes, name); break;
    case MeshFormat::Obj: mesh = io::readObj(bytes, name); break;
    case MeshFormat::Ply:
    case MeshFormat::PlyAscii: mesh = io::readPly(bytes, name); break;
    case MeshFormat::Off: mesh = io::readOff(bytes, name); break;
    case MeshFormat::Gltf: mesh = io::readGltf(bytes, name, false, baseDir, allowFiles); break;
    case MeshFormat::Glb: mesh = io::readGltf(bytes, name, true, baseDir, allowFiles); break;
  }
  // The readers check as they go; this is the promise of the header, kept cheaply.
  io::requireFinite(mesh, name);
  const size_t n = mesh.positions.size();
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    for (uint32_t v : mesh.triangles[t])
      if (v >= n)
        io::fail(name, "triangle " + std::to_string(t) + " refers to vertex " + std::to_string(v) + " of " +
                           std::to_string(n));
  return mesh;
}

TriMesh readMesh(const std::string& path) {
  const MeshFormat format = meshFormatFromPath(path);
  const FileBytes file(path);
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  const std::string baseDir = parent.empty() ? std::string(".") : parent.string();
  return readBytes(file.bytes(), format, path, baseDir, true);
}

namespace io {
std::vector<GltfPart> readGltfPartsFromFile(const std::string& path, std::string* assetExtrasJson) {
  const FileBytes file(path);
  if (file.bytes().empty()) fail(path, "empty file");
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  return readGltfParts(file.bytes(), path, parent.empty() ? std::string(".") : parent.string(), assetExtrasJson);
}
}  // namespace io

TriMesh readMeshFromMemory(std::string_view bytes, MeshFormat format, const std::string& name) {
  return readBytes(bytes, format, name, "", false);
}

std::string writeMeshToMemory(const TriMesh& mesh, MeshFormat format, const std::string& name) {
  io::requireWritable(mesh, name);
  switch (format) {
    case MeshFormat::Stl: return io::writeStl(mesh, false, name);
    case MeshFormat::StlAscii: return io::writeStl(mesh, true, name);
    case MeshFormat::Obj: return io::writeObj(mesh);
    case MeshFormat::Ply: return io::writePly(mesh, false);
    case MeshFormat::PlyAscii: return io::writePly(mesh, true);
    case MeshFormat::Off: return io::writeOff(mesh);
    case MeshFormat::Gltf: return io::writeGltf(mesh, false, name);
    case MeshFormat::Glb: return io::writeGltf(mesh, true, name);
  }
  io::fail(name, "unknown mesh format");
}

void writeMesh(const TriMesh& mesh, const std::string& path) { writeMesh(mesh, path, meshFormatFromPath(path)); }

void writeMesh(const TriMesh& mesh, const std::string& path, MeshFormat format) {
  writeFileAtomically(path, writeMeshToMemory(mesh, format, path));
}

// === Shared helpers

namespace io {

void requireFinite(const TriMesh& mesh, const std::string& name) {
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const Vec3& p = mesh.positions[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      fail(name, "vertex " + std::to_string(i) + " has a non-finite coordinate");
  }
}

void requireWritable(const TriMesh& mesh, const std::string& name) {
  requireFinite(mesh, name);
  if (mesh.positions.size() > std::numeric_limits<uint32_t>::max()) fail(name, "too many vertices to write");
  const size_t n = mesh.positions.size();
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    for (uint32_t v : mesh.triangles[t])
      if (v >= n)
        fail(name, "cannot write: triangle " + std::to_string(t) + " refers to vertex " + std::to_string(v) + " of " +
                       std::to_string(n));
}

void requireFloatRange(const TriMesh& mesh, const std::string& name) {
  const double kMax = double(std::numeric_limits<float>::max());
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const Vec3& p = mesh.positions[i];
    if (std::abs(p.x) > kMax || std::abs(p.y) > kMax || std::abs(p.z) > kMax)
      fail(name, "cannot write: vertex " + std::to_string(i) + " lies beyond the range of a float");
  }
}

std::string excerpt(std::string_view token) {
  std::string out;
  for (char c : token.substr(0, 24)) out += (c >= 32 && c < 127) ? c : '?';
  if (token.size() > 24) out += "...";
  return out;
}

Vec3 triangleNormal(const Vec3& a, const Vec3& b, const Vec3& c) {
  Vec3 n = glm::cross(b - a, c - a);
  double len = glm::length(n);
  return (len > 0.0 && std::isfinite(len)) ? n / len : Vec3(0.0);
}

namespace {

// Open addressing on the exact bit patterns of the three coordinates, keys stored in the slots (one cache miss per
// lookup), grows at half load; the slot of a corner a few steps ahead is prefetched. Bits is uint32_t for float
// corners and uint64_t for double corners. corner(c, xyz) writes corner c's coordinates.
template <class Bits, class Real, class Corner>
TriMesh weldCorners(size_t nCorners, Corner corner) {
  static_assert(sizeof(Bits) == sizeof(Real));
  struct Slot {
    Bits key[3];
    uint32_t id;
  };
  constexpr uint32_t kEmpty = std::numeric_limits<uint32_t>::max();
  constexpr size_t kAhead = 8;
  TriMesh mesh;
  mesh.triangles.resize(nCorners / 3);
  size_t capacity = 1024;
  while (capacity < nCorners / 3) capacity *= 2;  // a closed mesh has about corners/6 distinct vertices
  std::vector<Slot> table(capacity, Slot{{0, 0, 0}, kEmpty});
  mesh.positions.reserve(std::min(nCorners, capacity / 2));

  auto hash = [](const Bits* k) {
    uint64_t h = uint64_t(k[0]) * 0x9E3779B97F4A7C15ull;
    h ^= (uint64_t(k[1]) + 0x632BE59BD9B4E019ull) * 0xC2B2AE3D27D4EB4Full;
    h ^= (uint64_t(k[2]) + 0x165667B19E3779F9ull) * 0xD6E8FEB86659FD93ull;
    return size_t(h ^ (h >> 29) ^ (h >> 43));
  };
  auto keyOf = [&](size_t c, Bits* k) {
    Real xyz[3];
    corner(c, xyz);
    for (int i = 0; i < 3; ++i) {
      Real v = xyz[i] == Real(0) ? Real(0) : xyz[i];  // -0 -> +0
      std::memcpy(&k[i], &v, sizeof(Bits));
    }
  };

  for (size_t c = 0; c < nCorners; ++c) {
    size_t mask = table.size() - 1;
    if (c + kAhead < nCorners) {
      Bits ahead[3];
      keyOf(c + kAhead, ahead);
      __builtin_prefetch(&table[hash(ahead) & mask]);
    }
    Bits k[3];
    keyOf(c, k);
    size_t i = hash(k) & mask;
    uint32_t id = kEmpty;
    while (table[i].id != kEmpty) {
      const Slot& s = table[i];
      if (s.key[0] == k[0] && s.key[1] == k[1] && s.key[2] == k[2]) {
        id = s.id;
        break;
      }
      i = (i + 1) & mask;
    }
    if (id == kEmpty) {
      id = uint32_t(mesh.positions.size());
      table[i] = Slot{{k[0], k[1], k[2]}, id};
      Real p[3];
      std::memcpy(p, k, sizeof(p));
      mesh.positions.emplace_back(double(p[0]), double(p[1]), double(p[2]));
      if (mesh.positions.size() * 2 > table.size()) {
        std::vector<Slot> bigger(table.size() * 2, Slot{{0, 0, 0}, kEmpty});
        const size_t bigMask = bigger.size() - 1;
        for (uint32_t v = 0; v < mesh.positions.size(); ++v) {
          Bits key[3];
          for (int a = 0; a < 3; ++a) {
            const Real r = Real(mesh.positions[v][a]);  // exact: the position came from this Real
            std::memcpy(&key[a], &r, sizeof(Bits));
          }
          size_t j = hash(key) & bigMask;
          while (bigger[j].id != kEmpty) j = (j + 1) & bigMask;
          bigger[j] = Slot{{key[0], key[1], key[2]}, v};
        }
        table.swap(bigger);
      }
    }
    mesh.triangles[c / 3][c % 3] = id;
  }
  return mesh;
}

}  // namespace

TriMesh weldStlRecords(const char* records, size_t nTriangles) {
  return weldCorners<uint32_t, float>(3 * nTriangles, [records](size_t c, float* xyz) {
    const char* p = records + 50 * (c / 3) + 12 + 12 * (c % 3);
    for (int k = 0; k < 3; ++k) xyz[k] = loadScalar<float>(p + 4 * k);
  });
}

TriMesh weldDoubleCorners(const std::vector<double>& corners) {
  return weldCorners<uint64_t, double>(corners.size() / 3, [&corners](size_t c, double* xyz) {
    for (int k = 0; k < 3; ++k) xyz[k] = corners[3 * c + size_t(k)];
  });
}

}  // namespace io
}  // namespace engine
