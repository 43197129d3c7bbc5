// Area rendering of a piecewise-linear function on a triangulation onto a
// grid of any size over the same image: each output pixel takes the exact
// mean of the function over its footprint (the image's area divided
// evenly among the output pixels), computed from the triangles, not from
// pixels rendered first. This is how a .gtri file is read at another size
// (scaled reads, MIP levels): a triangulation has no pixel size of its own.
//
// Geometry. A mesh vertex (X, Y) in units of 1/scale pixel is the point
// (X / scale, Y / scale) of the image plane, pixel (x, y) covering
// [x - 1/2, x + 1/2] x [y - 1/2, y + 1/2]; output pixel (i, j) of an
// out_w x out_h grid covers [i, i + 1] x [j, j + 1] in units of w / out_w
// and h / out_h source pixels from (-1/2, -1/2). The mesh covers the
// rectangle of the pixel centres, half a pixel short of the image's edge:
// an output pixel takes the mean over the part of its footprint the mesh
// covers, and one the mesh does not reach (or reaches by less than 1e-4 of
// its area) takes the value of the nearest covered pixel of its row, or of
// the nearest covered row.
//
// The sum over a triangle's pieces is exact up to rounding: a piece is the
// triangle clipped to the footprint (a convex polygon), and a linear
// function's integral over it is its area times the function's value at its
// centroid. Rows are split between threads, each summing the triangles in
// their order, so the pixels are the same for any thread count.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "common/mesh.h"

namespace gtri {

struct AreaGrid {
    int src_w = 0, src_h = 0;  // the mesh's pixel grid (vertices in [0, src_w - 1] x [0, src_h - 1] pixels)
    int out_w = 0, out_h = 0;
    int scale = 1;             // vertex units per pixel
};

// Sums into out_w x out_h planes, one per channel, and then finish()es them.
class AreaAccumulator {
public:
    // `planes`: channels x out_h x out_w floats, overwritten.
    AreaAccumulator(const AreaGrid& grid, int channels, float* planes);
    // Adds the spline with corner values values[c][corner[t][k]] on every
    // triangle of m.
    void add_mesh(const TriMesh& m, const std::vector<std::array<int32_t, 3>>& corner,
                  const std::vector<const float*>& values, int threads);
    // Adds delta[c] over source pixel (x, y)'s square (where the mesh covers
    // it), as if that pixel's value had been raised by delta[c] there.
    void add_pixel_square(int x, int y, const float* delta);
    // The means: sums divided by the covered area, uncovered pixels filled.
    void finish();

private:
    void add_cell(int i, int j, double area, double cu, double cv, const double* g);
    AreaGrid grid_;
    int channels_;
    float* planes_;
    std::vector<float> coverage_;
    double kx_, ky_;  // output pixels per source pixel
};

// The exact area of the part of the triangle (u, v)[0..2] inside the box
// [u0, u1] x [v0, v1] and the integral of the linear function with values
// f[0..2] at its corners over that part (for tests and the accumulator).
void clipped_triangle_integral(const double* u, const double* v, const double* f, double u0, double u1, double v0,
                               double v1, double& area, double& integral);

}  // namespace gtri
