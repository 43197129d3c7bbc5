// What one candidate encoder is: the image (shared by all candidates), its
// parameters, and the container's fixed part. A plain struct the candidate's
// stages (fit_builder, trial_coder, the searches) read; the only fields that
// change during an encode are params.edges (CandidateEncoder::set_edges) and
// inner_threads (set_inner_threads), between searches.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "enc/coded_image.h"
#include "enc/progress.h"
#include "enc/structure.h"
#include "format/container.h"
#include "gtri/codec.h"

namespace gtri {

// How `auto` sets up one of its candidates (candidate_plan.h); the
// defaults are a single mesh mode's encoder.
struct CandidateOptions {
    SeedCache* seeds = nullptr;      // the adaptive candidates' shared seeds
    int seed_divisor = 16;           // adaptive: count / seed_divisor geodesic seeds
    int inner_threads = 1;           // threads for the per-triangle work
    bool corner_seeds = false;       // geodesic: sampling starts from corner points
    bool relocate_geodesic = false;  // geodesic: vertices relocated as the adaptive mesh's are
    StructureMode structure = StructureMode::Off;  // adaptive: the structure stage's segments are the mesh's edges
    std::shared_ptr<const CodedImage> image;  // shared by the candidates; null: made here
    ProgressMeter* progress = nullptr;        // the encode's progress and stop, if reported
};

struct CandidateSetup {
    const EncodeInput& in;
    EncodeParams params;
    std::shared_ptr<const CodedImage> image;
    SeedCache* seed_cache = nullptr;  // shared with the other adaptive candidates, if any
    int seed_divisor = 16;            // the adaptive mesh starts from count / seed_divisor geodesic points
    int inner_threads = 1;            // threads for the per-triangle work of this candidate
    bool corner_seeds = false;        // geodesic sampling starts from corner_points()
    StructureMode structure = StructureMode::Off;  // adaptive: starts from the structure's points, its segments edges
    ProgressMeter* progress = nullptr;  // each trial counts, and checks for a stop
    int position_shift = 0;           // the vertex lattice (position_grid.h)
    double relocation_gain = -1.0;    // relocate_vertices' least gain; < 0: no relocation
    Header header;                    // the container's header (version set per file)
    std::vector<std::string> names;   // channel names
    size_t fixed_bytes = 0;           // container + metadata: the part of a file that does not grow with the mesh

    CandidateSetup(const EncodeInput& input, const EncodeParams& p, const CandidateOptions& options);
    const PlaneLayout& layout() const { return image->layout; }
    // The meshing proper (geodesic dual) only applies to farthest point samples.
    bool geodesic_meshing() const { return params.mesh != MeshMode::Adaptive; }
};

}  // namespace gtri
