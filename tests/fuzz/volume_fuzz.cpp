// libFuzzer target for the CT volume readers (engine/src/volume_io.cpp): the same bytes go to the INR, NRRD
// and MetaImage parsers (each refuses the others' magic in a few bytes, so seeds of any format work as they
// are). A refusal is an engine::IoError; anything else (a crash, another exception, a leak, a hang, an
// allocation beyond -rss_limit_mb) is a bug. Seeds: tests/data/malformed_volumes and any small valid volume.
//
// Build: clang++ -fsanitize=fuzzer,address,undefined, linked with skullcut::engine (zlib; GDCM only because the
// engine library holds the DICOM reader too). Run: volume_fuzz -max_len=65536 CORPUS_DIR SEED_DIRS...

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "engine/error.h"
#include "engine/volume_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view bytes(reinterpret_cast<const char*>(data), size);
  for (const char* format : {"inr", "nrrd", "mha"}) {
    try {
      engine::Volume v = engine::readVolumeFromMemory(bytes, format, "<fuzz>");
      // A volume that was read must be consistent: the readers promise this.
      if (v.values.size() != v.nVoxels() || v.nx <= 0 || v.ny <= 0 || v.nz <= 0) __builtin_trap();
      if (!(v.spacing.x > 0.0 && v.spacing.y > 0.0 && v.spacing.z > 0.0)) __builtin_trap();
    } catch (const engine::IoError&) {
      // Refused with a message: the expected outcome for most inputs.
    }
  }
  return 0;
}
