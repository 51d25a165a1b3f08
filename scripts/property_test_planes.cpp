// Prints the property test's planar cuts (tests/cut/plane_cut_test.cpp: the CT skull, the phantom and
// the closed libcgal-demo meshes, 50 planes each, rho 0.05 mm or 1e-3 of the diagonal) one a line, as
// scripts/compare_plane_cuts.py reads them. Built against the engine library and the test support:
//   g++ -O1 -std=c++20 -DGLM_ENABLE_EXPERIMENTAL -DGLM_FORCE_XYZW_ONLY \
//     -DSKULLCUT_CGAL_DATA_DIR=\"$PWD/build/cgal-data/data\" -DSKULLCUT_TEST_DATA_DIR=\"$PWD/tests/data\" \
//     -DSKULLCUT_ASSETS_DIR=\"$PWD/assets\" -DSKULLCUT_BINARY_DIR=\"$PWD/build\" \
//     -DSKULLCUT_CGAL_DATA_TARBALL_FOR_TESTS=\"/usr/share/doc/libcgal-dev/data.tar.gz\" \
//     -Itests/support -Iengine/include scripts/property_test_planes.cpp tests/support/test_support.cpp \
//     build/engine/libskullcut_engine.a $(ls /usr/lib/x86_64-linux-gnu/libgdcm{MSFF,DICT,IOD,DSED,Common}.so) \
//     -lOSMesa -lz -lpthread -o build/property_test_planes
#include <cstdio>
#include <glm/geometric.hpp>
#include "engine/default_data.h"
#include "engine/mesh_io.h"
#include "engine/phantom.h"
#include "test_support.h"
int main() {
  struct M { std::string arg, name; engine::TriMesh mesh; };
  std::vector<M> ms;
  ms.push_back({"skull", "skull (CT)", engine::defaultSkullMesh()});
  ms.push_back({"phantom", "phantom", engine::skullPhantom({2.0})});
  for (const std::string& p : test::closedMeshPaths()) ms.push_back({p, test::meshName(p), engine::readMesh(p)});
  for (const M& m : ms) {
    const engine::Aabb box = m.mesh.bounds();
    const double rho = m.arg == "skull" || m.arg == "phantom" ? 0.05 : 1e-3 * glm::length(box.size());
    const auto planes = test::propertyTestPlanes(box, 50);
    for (int i = 0; i < 50; ++i)
      std::printf("%s %.17g %.17g,%.17g,%.17g %.17g,%.17g,%.17g\n", m.arg.c_str(), rho, planes[i].first.x,
                  planes[i].first.y, planes[i].first.z, planes[i].second.x, planes[i].second.y, planes[i].second.z);
  }
}
