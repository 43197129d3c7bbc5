// Connectivity as edge flips away from the Euclidean Delaunay triangulation
// (paper §4.2), coded in rounds: in each round the decoder visits the interior
// edges of its current mesh in canonical order (by vertex index pair) and,
// for each edge that still exists and can be flipped, reads one flag: flip it
// now or not. A flip list would pay for the order of the flips (the paper's
// K·log2(A) bits); a round only pays for which edges, and the flags are
// coded with context models (how the new diagonal's length compares with the
// old one's, whether a neighbouring edge flipped in this round, first round
// or later).
#pragma once
#include <cstdint>
#include <vector>

#include "mesh.h"
#include "range_coder.h"

namespace gtri {

using FlipRounds = std::vector<std::vector<uint8_t>>;  // flags per visited edge, per round

// Plans the rounds that bring `cur` (the Delaunay triangulation) to `target`
// (same vertices, same numbering): an edge is flipped when it is not in the
// target and its other diagonal is. `cur` ends as the mesh reached, which is
// `target` unless some target edge needs a flip through a non-target edge
// (then the nearest mesh the rounds reach). Returns the flip count.
size_t plan_flip_rounds(TriMesh& cur, const TriMesh& target, FlipRounds& rounds);

// Codes (and applies to `cur`) the planned rounds.
bool encode_flip_rounds(RangeEncoder& rc, TriMesh& cur, const FlipRounds& rounds);
// Decodes and applies; false on a corrupt stream. `max_flips` bounds the work.
bool decode_flip_rounds(RangeDecoder& rc, TriMesh& cur, size_t max_flips, size_t& flips);

}  // namespace gtri
