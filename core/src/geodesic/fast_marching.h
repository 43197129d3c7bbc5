// Riemannian fast marching on the pixel grid with Selling (Mirebeau) stencils:
// the scheme at pixel x is  sum_k rho_k max(0, u - U(x+v_k), u - U(x-v_k))^2 = h^2
// with H(x)^-1 = sum_k rho_k v_k v_k^T. It is monotone and causal (u is
// larger than every neighbour value it uses) however anisotropic H is, which
// the plain 8-neighbour update is not.
//
// Multi-source with Voronoi labels, and incremental: add_seed() propagates a
// wave only through the pixels the new seed is nearer to, so m insertions
// cost about one full propagation times log m.
#pragma once
#include <cstdint>
#include <vector>

#include "common/huge_pages.h"
#include "geodesic/metric.h"
#include "geodesic/radix_heap.h"

namespace gtri {

class GeodesicEngine {
public:
    explicit GeodesicEngine(const MetricField& metric);
    // The same, freeing the metric's tensors as soon as the stencils are
    // built (the metric is a third of the engine's peak at construction).
    explicit GeodesicEngine(MetricField&& metric);

    int width() const { return w_; }
    int height() const { return h_; }
    // Forget every seed.
    void clear();
    // One wave from several seeds at once (a multi-source run).
    void add_seeds(const std::vector<int32_t>& pixels, const std::vector<int32_t>& labels);
    void add_seed(int32_t pixel, int32_t label) { add_seeds({pixel}, {label}); }

    const PixelVector<double>& distance() const { return U_; }
    const PixelVector<int32_t>& labels() const { return label_; }
    // With undo recording on, the last wave can be taken back (a tentative
    // insertion: the meshing looks at a seed's cell before keeping it).
    void set_undo(bool on) { record_undo_ = on; }
    void undo_last_wave();
    // Pixels whose distance the last wave lowered.
    const std::vector<int32_t>& last_wave() const { return wave_pixels_; }
    // Frees the wave's working memory (queue, wave list, undo record): a
    // wave from many seeds at once fills them with a good part of the grid,
    // which would otherwise stay allocated beside what the caller builds next.
    void release_scratch();
    // Total local solves so far (a work counter for tests and benchmarks).
    uint64_t solves() const { return solves_; }
    // Largest |offset| component of any stencil (diagnostics).
    int max_offset() const { return max_offset_; }

private:
    // Hot per-pixel data of the scheme: the active offsets (entries with
    // rho 0 dropped, count n) and their weights. 24 bytes: the engine's
    // memory is what bounds the largest image.
    struct Stencil {
        float rho[3];
        int8_t dx[3], dy[3];
        uint8_t n;       // active terms
        uint8_t border;  // some offset leaves the grid: bounds checks and the 8-neighbour bound
        // Reverse stencil: rev_[rev_begin, next pixel's rev_begin) lists the
        // pixels whose update reads this one. Kept here, not in a separate
        // array, because a pixel is accepted soon after it was last solved,
        // while its stencil is still in cache.
        int32_t rev_begin;
    };
    static_assert(sizeof(Stencil) == 24, "the stencil grew");
    int32_t rev_end(int32_t y) const {
        return size_t(y) + 1 < stencil_.size() ? stencil_[size_t(y) + 1].rev_begin : int32_t(rev_.size());
    }
    // H in single precision: the exact start next to seeds and the
    // 8-neighbour bound only need it to a few digits.
    struct MetricSample {
        float xx, xy, yy;
    };
    void build(const MetricField& m, MetricField* consumed);
    double solve(int32_t x, int32_t& label) const;
    double solve_border(int32_t x, int32_t& label) const;

    int w_ = 0, h_ = 0;
    double pixel_ = 1.0;
    PixelVector<Stencil> stencil_;
    // A reverse stencil entry: the reading pixel's position relative to
    // the one read (stencil offsets stay within +-127 per axis).
    struct RevOffset {
        int8_t dx, dy;
    };
    PixelVector<RevOffset> rev_;  // reverse stencils, concatenated in pixel order
    PixelVector<MetricSample> seed_metric_;  // H, for the exact start near seeds
    PixelVector<double> U_;
    PixelVector<int32_t> label_;
    // Pixels accepted by the current wave, one bit each (a 2048² grid's bits
    // fit in a core's cache); cleared through wave_pixels_ when it ends.
    PixelVector<uint64_t> done_;
    bool done(int32_t p) const { return done_[size_t(p) >> 6] >> (p & 63) & 1; }
    std::vector<int32_t> wave_pixels_;
    uint64_t solves_ = 0;
    bool record_undo_ = false;
    struct Undo {
        int32_t pixel, label;
        double U;
    };
    std::vector<Undo> undo_;
    RadixHeap heap_;
    int max_offset_ = 0;
};

}  // namespace gtri
