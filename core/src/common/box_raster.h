// Box-filtered rendering: the decoded image reduced to an output no larger
// than it in either direction (MIP levels, reads at a fraction of the
// size), as OIIO's box filter reduces it (ImageBufAlgo::resize with
// "box"), computed from the triangulation without rendering the image.
//
// Output pixel (i, j) of an out_w x out_h grid has the footprint
// [i w / out_w, (i + 1) w / out_w] x [j h / out_h, (j + 1) h / out_h]
// (source pixel (x, y) covering [x, x + 1] x [y, y + 1]) and takes the
// plain mean of the source pixels whose centres lie in it, a closed box (a
// centre on a boundary counts in both pixels), as OIIO's box filter does.
// The decoded image is the spline sampled at the pixel centres; the sum
// over a triangle's run of pixels on a row is in closed form (a linear
// function's sum over a range), so the cost is the rasterisation's rows
// and the output's pixels, not a pixel-by-pixel render. Pixels whose
// decoded value is not the spline at their centre (vertices, anti-aliased
// pixels, painted lines) are added as corrections. Output rows are split
// between threads, each summing the triangles in their order: the same
// pixels for any thread count.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "common/mesh.h"

namespace gtri {

class BoxAccumulator {
public:
    // The src_w x src_h top left of a grid_w pixels wide raster (a padded
    // image's coded domain is larger than the image); out_w <= src_w,
    // out_h <= src_h; `planes`: channels x out_h x out_w floats, overwritten.
    BoxAccumulator(int src_w, int src_h, int grid_w, int out_w, int out_h, int channels, float* planes);
    // The spline with corner values values[c][corner[t][k]] at the centres
    // of the pixels m's triangles rasterise (raster.h; m in 1/scale pixel
    // units), and each vertex on a pixel centre's own value values[c][v].
    void add_mesh(const TriMesh& m, const std::vector<std::array<int32_t, 3>>& corner,
                  const std::vector<const float*>& values, int scale, int threads);
    // Source pixel (x, y)'s value raised by delta[c].
    void add_pixel(int x, int y, const float* delta);
    // Sums to means.
    void finish();

private:
    // One axis: which output pixels each source pixel's centre is in (the
    // first, and the next too when the centre is on their boundary), and
    // each output pixel's source pixels (first .. last).
    struct Axis {
        std::vector<int32_t> cell;  // per source pixel: the first output pixel holding its centre
        std::vector<uint8_t> tie;   // and 1 if the next holds it too
        std::vector<int32_t> first, last;  // per output pixel
        Axis(int64_t src, int64_t out);
    };
    // Row `row`'s source pixels x0 .. x0 + n - 1, valued a + b k at x0 + k.
    void add_run(int row, int x0, int n, const double* a, const double* b);
    template <class Sum>
    void add_run_to(Sum* sums, int row, int x0, int n, const double* a, const double* b);
    int src_w_, src_h_, grid_w_, out_w_, out_h_, channels_;
    float* planes_;
    Axis xs_, ys_;
    bool wide_;                 // footprints over 256 source pixels: sums in doubles
    std::vector<double> sums_;  // then: planar, channels_ planes of out_w x out_h
};

}  // namespace gtri
