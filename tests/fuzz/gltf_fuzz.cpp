// libFuzzer target for the GLTF loader: see fuzz_mesh_reader.h for what counts as a finding; run by scripts/fuzz.sh.
#include "fuzz_mesh_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return skullcut_fuzz::readMeshBytes(data, size, engine::MeshFormat::Gltf);
}
