#pragma once
// Private to engine/: GDCM's trace turned off, so that a refused DICOM file is one line of ours on
// stderr rather than GDCM's own warnings.

namespace engine::detail {

void quietGdcm();

}  // namespace engine::detail
