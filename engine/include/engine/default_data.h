#pragma once
// The default skull and the other named inputs the command line accepts in place of a file:
//   skull      the mesh of libcgal-demo's real CT (data/images/skull_2.9.inr, bone at iso 2.9),
//              meshed on first use and cached (see cacheDir)
//   skull-ct   that CT volume itself, extracted once from /usr/share/doc/libcgal-dev/data.tar.gz
//   phantom    the procedural skull phantom of phantom.h (needs no package)

#include <string>

#include "engine/mesh.h"
#include "engine/volume.h"

namespace engine {

constexpr double kDefaultSkullIso = 2.9;
constexpr int kDefaultSkullUpsampling = 2;  // the 3.9 mm CT is resampled to ~2 mm voxels before meshing

// $XDG_CACHE_HOME/skullcut, else $HOME/.cache/skullcut, else /tmp/skullcut-cache; created on demand.
std::string cacheDir();

// One member of a .tar.gz archive, read by streaming through it (zlib). Throws IoError when the
// archive is unreadable or has no such member.
std::string readTarGzMember(const std::string& archive, const std::string& member);

// Path of the cached skull CT, extracted from libcgal-demo's archive on first use. Throws IoError
// with the apt-get line to run when libcgal-demo is not installed.
std::string defaultSkullCtPath();

// The default skull mesh: the CT upsampled kDefaultSkullUpsampling times (trilinear), marching cubes
// at kDefaultSkullIso. Cached as an exact OFF file; the second call reads the cache.
TriMesh defaultSkullMesh();

// Whether name is one of the named inputs above.
bool isNamedInput(const std::string& name);
// A named mesh input ("skull", "phantom") or a mesh file.
TriMesh loadMeshInput(const std::string& nameOrPath);
// A named volume input ("skull-ct", "phantom") or a volume file or DICOM folder.
Volume loadVolumeInput(const std::string& nameOrPath);

}  // namespace engine
