// A fit: one trial mesh with its L2 spline (the coefficients before
// quantisation) and everything of it that does not depend on the step. The
// searches try many steps on one mesh, so fits are built once and cached
// (FitCache), keyed by the sample count and the recipe of the mesh.
#pragma once
#include <Eigen/Sparse>

#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "common/mesh.h"
#include "enc/sharp_edge_rd.h"
#include "format/flip_coder.h"
#include "format/payload.h"

namespace gtri {

// The recipes of a trial mesh on the first m samples: their Delaunay
// triangulation (cheap, for the rate search; the adaptive mesh adds its
// data-dependent flips and relocation), the geodesic mesh (with repairs),
// the geodesic mesh with exactly m vertices, or the samples' Delaunay
// triangulation without the adaptive mesh's flips (cheaper still: the
// fastest effort's step search).
enum class FitKind { SamplesDelaunay = 0, Geodesic = 1, GeodesicExact = 2, SamplesPlain = 3 };
inline bool samples_kind(FitKind k) { return k == FitKind::SamplesDelaunay || k == FitKind::SamplesPlain; }

struct FitKey {
    int count = 0;  // samples the mesh is made of
    FitKind kind = FitKind::SamplesDelaunay;
    bool operator<(const FitKey& o) const { return count != o.count ? count < o.count : int(kind) < int(o.kind); }
};

struct Fit {
    TriMesh dt;        // Delaunay triangulation of the vertices (decoder's start)
    TriMesh mesh;      // the coded mesh
    FlipRounds flip_rounds;  // dt -> mesh
    size_t flips = 0;
    std::vector<std::vector<double>> coefficients;  // [channel][unknown]
    Eigen::SparseMatrix<double> gram;  // the fit's Gram matrix (quantizer.h)
    VertexGraph graph;                 // the coefficient coder's neighbours
    int position_prior = 0;            // of dt.vertices (position_coder.h)
    std::vector<uint8_t> sharp;  // per interior edge of `mesh`; empty: none (version 1)
    // The sharp edges that pay at a step index (sharp_edge_rd.h), for the
    // index tried last (a size trial and its measurement come in pairs).
    uint8_t pruned_step = 0;
    std::shared_ptr<const SharpSpline> pruned;
    std::shared_ptr<const PayloadHead> head;  // the payload's positions and flips, once coded
    bool fallback = false;  // the meshing fell back (see meshing.h)
    int repairs = 0;
};

// The fits built so far, with their last use. A fit let go is rebuilt, the
// same (it depends on the samples and the image only), if asked for again.
class FitCache {
public:
    std::shared_ptr<Fit> find(const FitKey& key);  // null if not cached; marks it used
    void insert(const FitKey& key, std::shared_ptr<Fit> fit);
    // The least recently used fit of a samples' kind but `keep`, if more
    // than `limit` of those kinds are cached (0: no limit); else nothing.
    bool oldest_samples_fit_over(size_t limit, const FitKey& keep, FitKey& oldest) const;
    void erase(const FitKey& key);
    // Every fit of `kind` but those of count `keep`.
    void forget(FitKind kind, int keep);
    void clear();

private:
    std::map<FitKey, std::shared_ptr<Fit>> fits_;
    std::map<FitKey, uint64_t> used_;  // the clock at each fit's last use
    uint64_t clock_ = 0;
};

}  // namespace gtri
