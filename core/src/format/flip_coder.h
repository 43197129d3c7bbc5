// Connectivity as edge flips away from the Euclidean Delaunay triangulation
// (paper §4.2), coded in rounds: in each round the decoder visits the interior
// edges of its current mesh in canonical order (by vertex index pair) and,
// for each edge that still exists and can be flipped, reads one flag: flip it
// now or not. A flip list would pay for the order of the flips (the paper's
// K·log2(A) bits); a round only pays for which edges, and the flags are
// coded with context models (how the new diagonal's length compares with the
// old one's, whether a neighbouring edge flipped in this round, first round
// or later).
//
// Version 4 visits fewer edges: round 0 all of them, each later round only
// the edges of the triangles the previous round's flips made. Any other
// edge has the quadrilateral it had at its last visit, and the planner's
// decision depends on nothing else, so its flag would be a repeated 0.
#pragma once
#include <cstdint>
#include <vector>

#include "common/mesh.h"
#include "format/range_coder.h"

namespace gtri {

using FlipRounds = std::vector<std::vector<uint8_t>>;  // flags per visited edge, per round

// Which edges a round after the first visits: every interior edge (format
// versions 1-3) or those whose quadrilateral the previous round changed (4).
enum class FlipVisit { AllEdges, ChangedEdges };
inline FlipVisit flip_visit_for_version(int version) {
    return version >= 4 ? FlipVisit::ChangedEdges : FlipVisit::AllEdges;
}

// Plans the rounds that bring `cur` (the Delaunay triangulation) to `target`
// (same vertices, same numbering): an edge is flipped when it is not in the
// target and its other diagonal is. `cur` ends as the mesh reached, which is
// `target` unless some target edge needs a flip through a non-target edge
// (then the nearest mesh the rounds reach). Returns the flip count.
// `through`: an edge whose other diagonal is not in the target is flipped
// too when that diagonal crosses fewer target edges than it does (each such
// flip lowers their sum, so the rounds end), so the rounds reach targets a
// single flip cannot: a constrained triangulation's long segments, the
// adaptive and geodesic meshes' far flips. false: only flips onto target
// edges (the encoders before the structure candidate).
size_t plan_flip_rounds(TriMesh& cur, const TriMesh& target, FlipRounds& rounds, FlipVisit visit,
                        bool through = true);

// Codes (and applies to `cur`) the planned rounds.
bool encode_flip_rounds(RangeEncoder& rc, TriMesh& cur, const FlipRounds& rounds, FlipVisit visit);
// Decodes and applies; false on a corrupt stream. `max_flips` bounds the work.
bool decode_flip_rounds(RangeDecoder& rc, TriMesh& cur, size_t max_flips, size_t& flips, FlipVisit visit);

}  // namespace gtri
