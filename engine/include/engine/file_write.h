#pragma once
// Writing a whole file so that it is never half-written: the bytes go to a temporary file beside the
// target, which is renamed onto it only when complete. A failure leaves the old file (if any) as it
// was and no temporary behind.

#include <string>
#include <string_view>

namespace engine {

// Throws IoError naming path and the problem.
void writeFileAtomically(const std::string& path, std::string_view bytes);

}  // namespace engine
