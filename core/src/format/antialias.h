// Anti-aliased sharp edges and sub-pixel vertices (format version 9).
//
// A drawing's sides are anti-aliased: the pixels a side crosses hold the
// area mix of the colours on its two sides. A spline sampled at pixel
// centres draws a sharp edge as a staircase instead, and vertices on the
// pixel lattice put a side up to half a pixel off. Here:
//   - vertices that end a sharp edge may sit a quarter pixel step off their
//     pixel, (ox, oy) / 4 with ox, oy in -1 ... 2; coordinates below are
//     "fine", in eighths of a pixel (8 P + 2 o), so exact integer predicates
//     still decide everything;
//   - a pixel whose square (its centre +- half a pixel, closed) meets a
//     sharp edge takes the mean of the spline at 4 x 4 sub-samples, at
//     (2i - 3) / 8 pixel from its centre. Sub-samples have odd fine
//     coordinates and vertices even ones, so no sub-sample is a vertex; one
//     on an edge goes to one triangle by the rasteriser's rule (raster.h),
//     and one outside the image to none (the mean is over those inside).
// A pixel's value is then a fixed linear combination of the unknowns at
// its triangles' corners: its row. The decoder renders with the rows, the
// encoder fits with them, so both see the same pixels.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "common/mesh.h"
#include "format/wedges.h"

namespace gtri {

constexpr int kFineScale = 8;                   // fine units per pixel
constexpr int kOffsetUnit = 2;                  // a vertex offset step (1/4 pixel) in fine units
constexpr int kOffsetMin = -1, kOffsetMax = 2;  // offsets in steps: (-1/2, +1/2] pixel
constexpr int kSubsamples = 4;                  // per axis, in a pixel's square

using Offset = std::array<int8_t, 2>;

// m with its vertices in fine units, moved by `offsets` (one per vertex, or
// empty for none); triangles and adjacency as m's.
TriMesh fine_mesh(const TriMesh& m, const std::vector<Offset>& offsets);
// Every triangle keeps a positive area in fine units (moved vertices did
// not fold the mesh).
bool fine_mesh_is_positive(const TriMesh& fine);

// The pixels of the w x h grid whose closed square meets a sharp edge
// (edges[i] with sharp[i] set) of fine mesh `fine`: indices y w + x, sorted.
std::vector<uint32_t> antialiased_pixels(const TriMesh& fine, const std::vector<Edge>& edges,
                                         const std::vector<uint8_t>& sharp, int w, int h);

// The pixels of the w x h grid whose closed square meets fine segment p q
// (unsorted, each once).
std::vector<uint32_t> antialiased_pixels_of_segment(const Point& p, const Point& q, int w, int h);

// Per pixel of a list, its value as weights of unknowns (compressed rows):
// row k holds unknown[start[k] .. start[k + 1]) with weight[...].
struct PixelRows {
    std::vector<uint32_t> pixel;
    std::vector<uint32_t> start{0};
    std::vector<int32_t> unknown;
    std::vector<double> weight;
};

// The anti-aliased rows of `pixels` (sorted, from antialiased_pixels):
// the mean of the sub-samples' barycentric weights, accumulated in
// sub-sample order (row by row, left to right). `corner`: each triangle's
// unknowns (Wedges::corner). `centres`, if given, receives the rows of the
// same pixels sampled at their centres (a vertex's pixel: its primary
// unknown), which is what the spline without anti-aliasing gives them.
PixelRows antialias_rows(const TriMesh& fine, const std::vector<std::array<int32_t, 3>>& corner,
                         const std::vector<uint32_t>& pixels, int w, int h, PixelRows* centres = nullptr);
// antialias_rows' `centres` alone (one sample a pixel, not seventeen): the spline at the
// centres of `pixels`.
PixelRows centre_rows(const TriMesh& fine, const std::vector<std::array<int32_t, 3>>& corner,
                      const std::vector<uint32_t>& pixels, int w, int h);

// Whether the closed segment p q (fine) meets the closed square of pixel
// (x, y).
bool segment_meets_pixel(const Point& p, const Point& q, int64_t x, int64_t y);
// Triangle t of a fine mesh, ready for point tests: whether fine point
// (x, y) belongs to it by the rasteriser's rule (raster.h), and if so its
// barycentric weights of corners 0 and 1.
struct FineTriangle {
    int64_t a[3], b[3], c[3];  // edge k's function a x + b y + c (opposite corner k)
    bool inclusive[3];
    int64_t area2;
    int64_t x0, x1, y0, y1;  // bounding box
    FineTriangle(const TriMesh& fine, size_t t);
    int64_t edge(int k, int64_t x, int64_t y) const { return a[k] * x + b[k] * y + c[k]; }
    bool inside(int64_t x, int64_t y) const {
        if (x < x0 || x > x1 || y < y0 || y > y1) return false;
        for (int k = 0; k < 3; ++k) {
            const int64_t e = edge(k, x, y);
            if (e < 0 || (e == 0 && !inclusive[k])) return false;
        }
        return true;
    }
    bool holds(int64_t x, int64_t y, double& b0, double& b1) const {
        if (!inside(x, y)) return false;
        const double inv = 1.0 / double(area2);
        b0 = double(edge(0, x, y)) * inv;
        b1 = double(edge(1, x, y)) * inv;
        return true;
    }
};
// Sub-sample s (0 ... kSubsamples^2 - 1) of a pixel: its fine offset from
// the pixel's centre.
int subsample_dx(int s);
int subsample_dy(int s);

// plane[pixel] = sum of weight * values[unknown], per row, in row order.
void apply_rows(const PixelRows& rows, const float* values, float* plane);

}  // namespace gtri
