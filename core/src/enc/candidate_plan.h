// The candidates of MeshMode::Auto: which mesh modes and settings each
// effort tries for a request (an effort x candidate table, as libwebp's
// method -> tools map), how they group into tasks that share work, and the
// parameters each runs with. No mesh wins everywhere: the error-driven mesh
// at most rates, the paper's geodesic mesh at the lowest, where its
// triangles follow image edges. docs/ENCODER.md, "Candidates and efforts".
#pragma once
#include <cstddef>
#include <vector>

#include "enc/structure.h"
#include "gtri/codec.h"

namespace gtri {

struct Candidate {
    MeshMode mode;
    bool edges;
    int effort;                // the lowest effort that tries it
    double anisotropy = -1.0;  // < 0: the rule of candidate_params
    int seed_divisor = 16;     // adaptive: count / seed_divisor geodesic seeds
    bool corners = false;      // geodesic: sampling starts from corner points
    int position_shift = 0;    // the vertex lattice (position_grid.h)
    StructureMode structure = StructureMode::Off;  // adaptive: the structure stage's segments as edges
};

struct CandidatePlan {
    // In the order a serial run tries them; the first is an adaptive one,
    // which runs alone and first: when it is exact, nothing after it can
    // win and no other task starts.
    std::vector<Candidate> candidates;
    // Indices of candidates encoded one after another on one encoder: the
    // geodesic candidates of one metric share their farthest point samples
    // (the costliest part); every other candidate is a task of its own.
    std::vector<std::vector<size_t>> tasks;
    // Under a rate below kLatticeBpp: candidates on the vertex lattice of
    // every other pixel are in the plan, and a winner on it tries the
    // coarser lattices next (encoder.cpp).
    bool lattice_search = false;
    int densest_seed_divisor = 16;  // of the adaptive candidates (SeedCache)
};

// `params` with its effort resolved; target_bpp: the rate aimed at (the
// default's under no request), 0 under a quality or a vertex count.
CandidatePlan plan_candidates(const EncodeParams& params, double target_bpp);
// The parameters candidate c runs with.
EncodeParams candidate_params(const EncodeParams& params, const Candidate& c);

}  // namespace gtri
