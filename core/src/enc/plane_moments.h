// Row prefix sums of the encoder's planes. The encoder's inner loops (the
// fit's rasterised sums, the flips' and the relocation's triangle errors,
// the sharp-edge evidence) need, over runs of pixels along a row, only the
// sums of f, of k f (k the pixel's place in the run) and of f^2; the other
// terms have closed forms in the run's length. With these prefix sums a run
// costs two lookups instead of a loop over its pixels.
#pragma once
#include <cstddef>
#include <vector>

namespace gtri {

class PlaneMoments {
public:
    // planes[c] points at a w x h plane (kept: planes() hands them on).
    PlaneMoments(const std::vector<const float*>& planes, int w, int h);

    struct Run {
        double f = 0, kf = 0, ff = 0;  // sums of f, k f and f^2, k = 0 .. n - 1
    };
    // Channel c over pixels x0 .. x0 + n - 1 of row y (0 <= x0, n >= 0,
    // x0 + n <= width).
    Run run(size_t c, int y, int x0, int n) const {
        const double* a = &data_[((size_t(y) * row_ + size_t(x0)) * channels_ + c) * 3];
        const double* b = a + size_t(n) * channels_ * 3;
        const double f = b[0] - a[0];
        return {f, (b[1] - a[1]) - double(x0) * f, b[2] - a[2]};
    }

    const std::vector<const float*>& planes() const { return planes_; }
    int width() const { return w_; }
    int height() const { return h_; }
    size_t channels() const { return channels_; }

private:
    std::vector<const float*> planes_;
    int w_, h_;
    size_t channels_, row_;    // row_: w + 1 prefix entries a row
    std::vector<double> data_;  // per row, prefix position, channel: sum f, sum x f, sum f^2
};

// Closed forms over a run of n pixels: sum k and sum k^2, k = 0 .. n - 1.
inline double run_k1(double n) { return n * (n - 1.0) / 2.0; }
inline double run_k2(double n) { return (n - 1.0) * n * (2.0 * n - 1.0) / 6.0; }

// Sum over the run of (f - (s0 + g k))^2: an affine function's squared error.
inline double run_affine_sse(const PlaneMoments::Run& r, double n, double s0, double g) {
    return r.ff - 2.0 * (s0 * r.f + g * r.kf) + s0 * s0 * n + 2.0 * s0 * g * run_k1(n) + g * g * run_k2(n);
}

}  // namespace gtri
