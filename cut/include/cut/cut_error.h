#pragma once
// The error every cut throws when it refuses: the planar cut, the contour and solid cuts, the scene cut and
// the reference clip. A refused cut changes nothing.

#include "engine/error.h"

namespace cut {

// Why a cut was refused: the plane misses, the input is not manifold, the plane touches the surface
// tangentially, the section's loops touch. The input is never modified.
class CutError : public engine::GeometryError {
 public:
  using engine::GeometryError::GeometryError;
};

}  // namespace cut
