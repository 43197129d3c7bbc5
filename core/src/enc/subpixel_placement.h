// Sub-pixel offsets of the vertices that end sharp edges (format version 9,
// antialias.h; encoder only).
//
// A side of a drawing runs between corners that are rarely pixel centres;
// with anti-aliased sharp edges, a vertex a quarter pixel step off its pixel
// puts the side where the image has it. Each vertex that may move tries
// every offset of the lattice (-1/4 ... +1/2 on each free axis), the values
// held, and takes the one that lowers the error of the pixels around its
// star by more than the offset's bits cost; two passes, since neighbours
// move each other's sides. The error is measured as the decoder draws the
// pixels (point samples, and the sub-samples of the pixels that the star's
// and its neighbours' sharp edges cross), on the triangles around the star:
// an estimate for the choice, the trial measures the file exactly.
#pragma once
#include <vector>

#include "common/mesh.h"
#include "format/antialias.h"
#include "format/wedges.h"

namespace gtri {

struct OffsetPrice {
    std::vector<double> weight;  // per coded channel: its weight in the image's error
    double bit_price = 0;        // weighted squared error (coded units) a bit is worth
};

// `coefficients` [channel][unknown] on `wedges` of `mesh` with `sharp`;
// planes of gw x gh. One offset per vertex (zero where it stays).
std::vector<Offset> choose_offsets(const TriMesh& mesh, const Wedges& wedges, const std::vector<Edge>& edges,
                                   const std::vector<uint8_t>& sharp,
                                   const std::vector<std::vector<double>>& coefficients,
                                   const std::vector<const float*>& planes, int gw, int gh, const OffsetPrice& price);

}  // namespace gtri
