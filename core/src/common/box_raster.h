// Box-filtered rendering: the decoded image's mean over each output
// pixel's footprint, for an output no larger than the image in either
// direction (MIP levels, reads at a fraction of the size), computed from
// the triangulation without rendering the image first.
//
// The decoded image is the spline sampled at the pixel centres, each pixel
// read as its square: output pixel (i, j) of an out_w x out_h grid covers
// [i, i + 1] x [j, j + 1] in units of w / out_w and h / out_h source
// pixels, and takes the mean of the source pixels' values weighted by the
// part of their square inside it (OIIO's box filter on the decoded image,
// so a level scores as that would). The sum over a triangle's run of pixels
// on a row is in closed form (a linear function's sum over a range), so the
// cost grows with the output's pixels and the mesh's rows, not with the
// image's pixels. Pixels whose decoded value is not the spline at their
// centre (vertices, anti-aliased pixels, painted lines) are added as
// corrections. Output rows are split between threads, each summing the
// triangles in their order: the same pixels for any thread count.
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
    // Row `row`'s share wy of source pixels x0 .. x0 + n - 1, valued a + b k
    // at x0 + k.
    void add_run(int row, double wy, int x0, int n, const double* a, const double* b);
    template <class Sum>
    void add_run_to(Sum* sums, int row, double wy, int x0, int n, const double* a, const double* b);
    int src_w_, src_h_, grid_w_, out_w_, out_h_, channels_;
    float* planes_;
    bool wide_;                 // footprints over 256 source pixels: sums in doubles
    std::vector<double> sums_;  // then: planar, channels_ planes of out_w x out_h
    struct Column {
        int32_t full0, full1;        // source pixels wholly inside
        int32_t cut0, cut1;          // the pixels its start and end cut (-1: none)
        double cut0_share, cut1_share;
    };
    std::vector<Column> columns_;     // per output column
    std::vector<int32_t> column_of_;  // per source column: the first output column it meets
    std::vector<double> share_of_;    // and the share of the pixel in it
};

}  // namespace gtri
