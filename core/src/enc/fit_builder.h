// The trial meshes of one candidate: its vertex samples (farthest points,
// or the adaptive mesh's error-driven ones) and, for a count and a recipe
// (FitKind), the mesh with its L2 spline fit: Delaunay or geodesic
// connectivity, the adaptive mesh's data-dependent flips, the vertices
// relocated to where their stars fit best, the sharp edges proposed.
// docs/ENCODER.md, "Fits".
#pragma once
#include <memory>
#include <vector>

#include "enc/candidate_setup.h"
#include "enc/fit.h"
#include "enc/spline_fit.h"
#include "geodesic/meshing.h"

namespace gtri {

// Puts a mesh on the canonical (Morton) vertex order the file uses.
TriMesh to_canonical_order(const TriMesh& in);

class FitBuilder {
public:
    explicit FitBuilder(CandidateSetup& setup);
    // Samples up to `count` vertex candidates, corners first (again from the
    // start when called again).
    void sample(int count);
    bool sampled() const { return !samples_.empty(); }
    int max_vertices() const { return int(samples_.size()); }
    int requested_samples() const { return requested_samples_; }  // the count sample() was asked for
    // The fit of the first m samples by `kind`; null if the mesh or fit failed.
    std::shared_ptr<Fit> build(int m, FitKind kind);

private:
    // The fastest effort's seed grid: half resolution; a quarter above
    // kHugeImagePixels, where the seeds' fast marching is a quarter of the encode.
    int seed_grid_factor() const;
    int relocation_cycles() const;

    CandidateSetup& s_;
    const EncodeParams& params_;  // (set_edges changes them between encodes)
    const PlaneLayout& L_;
    const std::vector<const float*>& planes_;  // the coded planes
    const PlaneMoments* moments_;              // their row prefix sums (the fits' pixel sums)
    const int& inner_threads_;
    const int position_shift_;
    const double relocation_gain_;
    std::unique_ptr<FarthestPointMesher> mesher_;  // geodesic candidates: the meshing of their samples
    std::vector<int32_t> samples_;                 // vertex candidates in insertion order
    // The structure candidate's (CandidateSetup::structure): its segments
    // as pixel-index pairs, and each pixel's index among the samples (-1).
    std::vector<std::array<int32_t, 2>> constraints_;
    std::vector<int32_t> sample_index_;
    // The structure candidate's mesh of the first m samples: their
    // constrained Delaunay triangulation, flipped towards the image with
    // the segments locked. False if it cannot be built.
    bool build_structure_mesh(int m, Fit& f, SplineSums& sums);
    // Relocates m's vertices (relocate_vertices), each star judged on the
    // spline with the sharp edges choose_sharp_edges proposes, if any (a
    // vertex then moves onto the step its sharp edges are to follow, where
    // the smooth spline would have it straddle the step; docs/ENCODER.md,
    // "Fits"), else on `coefficients`, the smooth fit's (moved vertices'
    // values updated). The moves made, -1 if a fit failed.
    int move_vertices(TriMesh& m, std::vector<std::vector<double>>& coefficients);
    // The fit's last part on its mesh and sums: the proposed sharp edges,
    // the coefficient coder's graph, the position prior.
    bool finish_fit(const std::shared_ptr<Fit>& f, const SplineSums& sums);
    int requested_samples_ = 0;
};

}  // namespace gtri
