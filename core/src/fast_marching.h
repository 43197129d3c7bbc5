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

#include "metric.h"

namespace gtri {

class GeodesicEngine {
public:
    explicit GeodesicEngine(const MetricField& metric);

    int width() const { return w_; }
    int height() const { return h_; }
    // Forget every seed.
    void clear();
    // One wave from several seeds at once (a multi-source run).
    void add_seeds(const std::vector<int32_t>& pixels, const std::vector<int32_t>& labels);
    void add_seed(int32_t pixel, int32_t label) { add_seeds({pixel}, {label}); }

    const std::vector<double>& distance() const { return U_; }
    const std::vector<int32_t>& labels() const { return label_; }
    // With undo recording on, the last wave can be taken back (a tentative
    // insertion: the meshing looks at a seed's cell before keeping it).
    void set_undo(bool on) { record_undo_ = on; }
    void undo_last_wave();
    // Pixels whose distance the last wave lowered.
    const std::vector<int32_t>& last_wave() const { return wave_pixels_; }
    // Total local solves so far (a work counter for tests and benchmarks).
    uint64_t solves() const { return solves_; }
    // Largest |offset| component of any stencil (diagnostics).
    int max_offset() const { return max_offset_; }

private:
    struct Stencil {
        int16_t dx[3], dy[3];
        float rho[3];
    };
    double solve(int32_t x, int32_t& label) const;

    int w_ = 0, h_ = 0;
    double pixel_ = 1.0;
    std::vector<Stencil> stencil_;
    // Pixels near the border whose stencil reaches outside the grid: they
    // also take the 8-neighbour Dijkstra bound, so no pixel is unreachable.
    std::vector<uint8_t> border_band_;
    std::vector<int32_t> rev_start_, rev_;  // reverse stencils (CSR)
    std::vector<Tensor2> seed_metric_;      // H, for the exact start near seeds
    std::vector<double> U_;
    std::vector<int32_t> label_;
    std::vector<uint32_t> done_;            // wave stamp of the last acceptance
    uint32_t wave_ = 0;
    std::vector<int32_t> wave_pixels_;
    uint64_t solves_ = 0;
    bool record_undo_ = false;
    struct Undo {
        int32_t pixel, label;
        double U;
    };
    std::vector<Undo> undo_;
    int max_offset_ = 0;
};

}  // namespace gtri
