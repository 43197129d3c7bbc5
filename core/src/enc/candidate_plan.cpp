#include "enc/candidate_plan.h"

#include <algorithm>
#include <iterator>

#include "enc/encode_config.h"

namespace gtri {

CandidatePlan plan_candidates(const EncodeParams& params, double target_bpp) {
    // With sharp edges on, the adaptive mesh is tried with and without them
    // (its sampling differs: with them it puts vertices on steps) and the
    // geodesic mesh with them only: chosen by rate-distortion, they do not
    // lose to the same mesh without them. Effort 2 keeps the three that win
    // most often; effort 1 the one single candidate that loses least.
    std::vector<Candidate> all = {{MeshMode::Adaptive, false, 3}};
    if (params.edges) {
        all.push_back({MeshMode::Adaptive, true, 2});
        all.push_back({MeshMode::Geodesic, true, 2});
        // The geodesic mesh again, its sampling started from the image's
        // corner points: better on geometric images where the geodesic mesh wins.
        all.push_back({MeshMode::Geodesic, true, 3, -1.0, 16, true});
    } else {
        all.push_back({MeshMode::Geodesic, false, 2});
    }
    // The adaptive meshes again with more seeds: which samples an image
    // rewards is chaotic, so both densities run and the better stays.
    all.push_back({MeshMode::Adaptive, false, 1, -1.0, 6});
    if (params.edges) all.push_back({MeshMode::Adaptive, true, 3, -1.0, 6});
    // The adaptive mesh on the image's structure: its edges found as
    // segments (structure.h), which the mesh keeps as edges: the best on
    // most geometric images, and fast (few vertices in flat regions); one-
    // pixel lines as lines or as steps (neither wins everywhere).
    if (params.edges) {
        all.push_back({MeshMode::Adaptive, true, 2, -1.0, 16, false, 0, StructureMode::Lines});
        all.push_back({MeshMode::Adaptive, true, 3, -1.0, 16, false, 0, StructureMode::Steps});
    }
    // At the lowest rates the geodesic mesh's standalone alpha 1.5 beats the
    // 1.0 of `auto` on some images and loses on others; files there are
    // small and fast to make, so both run.
    if (params.edges && params.anisotropy < 0 && target_bpp > 0 && target_bpp < kLowRateBpp) {
        all.push_back({MeshMode::Geodesic, true, 3, 1.5});
        all.push_back({MeshMode::Geodesic, true, 3, 1.5, 16, true});
    }
    // At low rates a vertex's position is a third to a half of its bits: the
    // adaptive meshes again on the lattice of every other pixel, which saves
    // about two of them (not at the fastest effort, whose one candidate would
    // take three times as long), and of the geodesic ones the plain mesh with
    // sharp edges, the one that wins there.
    CandidatePlan plan;
    plan.lattice_search = params.position_shift < 0 && target_bpp > 0 && target_bpp < kLatticeBpp &&
                          params.target_bpp > 0;
    if (plan.lattice_search) {
        const size_t n = all.size();
        for (size_t k = 0; k < n; ++k)
            if (all[k].mode == MeshMode::Adaptive && all[k].structure == StructureMode::Off) {
                all.push_back(all[k]);
                all.back().position_shift = 1;
                all.back().effort = std::max(all[k].effort, 2);
            }
        if (params.edges) all.push_back({MeshMode::Geodesic, true, 3, -1.0, 16, false, 1});
    }
    std::vector<Candidate>& candidates = plan.candidates;
    for (const Candidate& c : all)
        if (c.effort <= params.effort) candidates.push_back(c);
    const auto first_adaptive = std::find_if(candidates.begin(), candidates.end(),
                                             [](const Candidate& c) { return c.mode == MeshMode::Adaptive; });
    std::rotate(candidates.begin(), first_adaptive, first_adaptive + 1);
    std::vector<size_t> geodesic;
    for (size_t k = 0; k < candidates.size(); ++k) {
        // (Only geodesic candidates of one metric and sampling share samples.)
        if (candidates[k].mode == MeshMode::Geodesic && params.vertices == 0 && candidates[k].anisotropy < 0 &&
            !candidates[k].corners && candidates[k].position_shift == 0)
            geodesic.push_back(k);
        else plan.tasks.push_back({k});
    }
    if (!geodesic.empty())
        plan.tasks.insert(plan.tasks.begin() + std::min<ptrdiff_t>(1, ptrdiff_t(plan.tasks.size())), geodesic);
    for (const Candidate& c : candidates) plan.densest_seed_divisor = std::min(plan.densest_seed_divisor, c.seed_divisor);
    return plan;
}

EncodeParams candidate_params(const EncodeParams& params, const Candidate& c) {
    EncodeParams p = params;
    p.mesh = c.mode;
    p.edges = c.edges;
    if (params.position_shift < 0) p.position_shift = c.position_shift;
    // Under rate control with sharp edges beside it, the geodesic mesh does
    // better with alpha 1.0 than with its standalone default 1.5.
    if (p.anisotropy < 0 && p.mesh == MeshMode::Geodesic) p.anisotropy = 1.0;
    if (c.anisotropy >= 0) p.anisotropy = c.anisotropy;
    return p;
}

}  // namespace gtri
