// The canonical vertex order of the file: pixel positions in Morton (Z)
// order, the key interleaving the bits of x (even positions) and y (odd).
// The position coder's tree visits vertices in it and the Delaunay
// triangulation's perturbation ranks vertices by it (docs/FORMAT.md).
#pragma once
#include <cstdint>
#include <vector>

#include "common/geometry.h"

namespace gtri {

uint64_t morton_key(const Point& p);
// Sorts points into the canonical (Morton) order; removes duplicates.
void sort_canonical(std::vector<Point>& pts);

}  // namespace gtri
