// The structure stage (issue 37): the image's edges as a vector drawing.
// Edge pixels are found as in Canny (the largest eigenvalue of the colour
// gradient's tensor, thinned across the edge), each localised to a fraction
// of a pixel along its gradient, linked into chains, and each chain
// simplified (Douglas-Peucker) into the fewest segments within a
// tolerance, so a polygon's side becomes one segment and its corners the
// segments' ends. The ends go to the pixel lattice (the file's positions;
// the sub-pixel stage may move them by quarters later), and segments that
// would cross one another or meet a point inside are dropped, longest kept,
// so what remains can be the constraints of a triangulation.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "common/geometry.h"

namespace gtri {

struct StructureParams {
    double min_step = 0.05;       // the least step across an edge (plane units), as the sharp edges'
    double tolerance = 0.75;      // the simplification's, in pixels
    int min_chain = 8;            // shorter chains (in edge pixels) are texture, not structure
    bool merge_thin_lines = true; // a one-pixel line is one chain along its middle, else its two sides
};

// Which structure an adaptive candidate is built on (candidate_plan.h):
// none, or the structure with one-pixel lines as one segment (drawn by the
// line stage) or as two steps a pixel apart. Neither wins everywhere
// (bench/TRIED.md), and both are fast.
enum class StructureMode : uint8_t { Off = 0, Lines = 1, Steps = 2 };

struct Structure {
    // Lattice points, most important first (the ends of the longest
    // segments first): a prefix of them is a structure of its own.
    std::vector<Point> points;
    // Segments as indices into `points`, longest first; none cross, none
    // passes through a point but its ends.
    std::vector<std::array<int32_t, 2>> segments;
};

// `planes`: the coded planes (w x h each, values about [0, 1]).
Structure find_structure(const std::vector<const float*>& planes, int w, int h, const StructureParams& params);

}  // namespace gtri
