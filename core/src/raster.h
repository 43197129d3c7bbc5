// Scan conversion of a triangulation over the pixel-centre grid. Vertex and
// pixel coordinates are integers, so inside tests are exact: every pixel
// centre of the rectangle that is not a vertex lands in exactly one triangle
// (a pixel on an edge shared by two triangles goes to one of them by a
// top-left style rule; edges on the image border are inclusive). Pixels at
// vertices are left to the caller: the spline there is the vertex's own
// value, whichever triangle one looks from, and a fan rule cannot give them
// to exactly one triangle at border vertices.
#pragma once
#include <algorithm>
#include <cstdint>
#include <functional>
#include <vector>

#include "mesh.h"

namespace gtri {

// Calls span(y, lo, hi) for every row y of triangle A, B, C (counter-
// clockwise, positive area) with the pixel centres lo..hi inside it; edge k
// (opposite vertex k: B->C, C->A, A->B) counts its own pixels when
// inclusive[k]. Exact integer arithmetic.
template <class Span>
void triangle_spans(const Point& A, const Point& B, const Point& C, const bool inclusive[3], Span&& span);

// Calls visit(pixel_index, w0, w1, w2) for every non-vertex pixel centre inside
// triangle t, with barycentric weights of the triangle's vertices 0, 1, 2.
template <class Visit>
void raster_triangle(const TriMesh& m, int t, int width, Visit&& visit);

// Calls run(first, last) on runs of m's triangles of about equal area, on up
// to `threads` threads (one run on the caller's). For per-triangle work whose
// results depend only on the triangle: the same results for any count.
// Meshes under 2^15 pixels run on the caller's thread alone.
void for_each_triangle_run(const TriMesh& m, int threads, const std::function<void(size_t, size_t)>& run);

// Every pixel of a w x h image -> its triangle (for tests and diagnostics).
std::vector<int32_t> pixel_owners(const TriMesh& m, int w, int h, std::vector<uint8_t>* hits = nullptr);

// Renders the piecewise-linear spline with vertex values `values` (one per
// vertex) into `plane` (w x h).
void render_plane(const TriMesh& m, const float* values, int w, int h, float* plane);
// The same with one value per corner unknown: corner[t][k] indexes `values`
// (wedges.h); a vertex's own pixel takes values[vertex] (its primary value).
// `threads` > 1 splits a large image between threads (the same pixels).
void render_plane(const TriMesh& m, const std::vector<std::array<int32_t, 3>>& corner, const float* values,
                  int w, int h, float* plane, int threads = 1);

// ---- implementation ----
namespace detail {
inline int64_t floor_div(int64_t a, int64_t b) {  // b > 0
    int64_t q = a / b;
    if ((a % b != 0) && (a < 0)) --q;
    return q;
}
inline int64_t ceil_div(int64_t a, int64_t b) { return -floor_div(-a, b); }
// Edge p -> q owns the pixels lying on it when it points "down-ish": exactly
// one of the two directions of a shared edge does.
inline bool owns_edge(const Point& p, const Point& q) {
    int dy = q[1] - p[1], dx = q[0] - p[0];
    return dy > 0 || (dy == 0 && dx > 0);
}
// The edge function of p -> q: orient(p, q, (x, y)) = a*x + b*y + c.
struct EdgeFunction {
    int64_t a, b, c;
    int64_t operator()(int64_t x, int64_t y) const { return a * x + b * y + c; }
};
inline EdgeFunction edge_function(const Point& p, const Point& q) {
    const int64_t a = -(int64_t(q[1]) - p[1]), b = int64_t(q[0]) - p[0];
    return {a, b, -(a * p[0] + b * p[1])};
}
}  // namespace detail

template <class Span>
void triangle_spans(const Point& A, const Point& B, const Point& C, const bool inclusive[3], Span&& span) {
    // E_k(x, y), positive inside.
    const detail::EdgeFunction E[3] = {detail::edge_function(B, C), detail::edge_function(C, A),
                                       detail::edge_function(A, B)};
    const int ymin = std::min({A[1], B[1], C[1]}), ymax = std::max({A[1], B[1], C[1]});
    const int xmin = std::min({A[0], B[0], C[0]}), xmax = std::max({A[0], B[0], C[0]});
    for (int y = ymin; y <= ymax; ++y) {
        int64_t lo = xmin, hi = xmax;
        for (int k = 0; k < 3; ++k) {
            // a*x + (b*y + c) > 0  (>= 0 when inclusive)
            const int64_t a = E[k].a, b = E[k].b * y + E[k].c;
            if (a == 0) {
                if (b < 0 || (b == 0 && !inclusive[k])) { lo = 1; hi = 0; }
            } else if (a > 0) {
                int64_t bound = inclusive[k] ? detail::ceil_div(-b, a) : detail::floor_div(-b, a) + 1;
                lo = std::max(lo, bound);
            } else {
                int64_t bound = inclusive[k] ? detail::floor_div(b, -a) : detail::ceil_div(b, -a) - 1;
                hi = std::min(hi, bound);
            }
        }
        if (lo <= hi) span(y, int(lo), int(hi));
    }
}

template <class Visit>
void raster_triangle(const TriMesh& m, int t, int width, Visit&& visit) {
    const auto& T = m.tris[size_t(t)];
    const Point& A = m.vertices[size_t(T[0])];
    const Point& B = m.vertices[size_t(T[1])];
    const Point& C = m.vertices[size_t(T[2])];
    const int64_t area2 = orient(A, B, C);
    if (area2 <= 0) return;
    // Edge k is opposite vertex k: e0 = B->C, e1 = C->A, e2 = A->B. The
    // barycentric weight of vertex k is E_k / area2.
    const Point* P[3] = {&B, &C, &A};
    const Point* Q[3] = {&C, &A, &B};
    const detail::EdgeFunction E0 = detail::edge_function(B, C), E1 = detail::edge_function(C, A);
    bool inclusive[3];
    for (int k = 0; k < 3; ++k) inclusive[k] = m.nbr[size_t(t)][size_t(k)] < 0 || detail::owns_edge(*P[k], *Q[k]);
    const double inv = 1.0 / double(area2);
    triangle_spans(A, B, C, inclusive, [&](int y, int lo, int hi) {
        // The triangle's own vertices on this row, in order: skipped.
        int skip[3], nskip = 0;
        for (const Point* V : {&A, &B, &C})
            if ((*V)[1] == y && (*V)[0] >= lo && (*V)[0] <= hi) skip[nskip++] = (*V)[0];
        for (int a = 1; a < nskip; ++a)  // at most three: insertion
            for (int b = a; b > 0 && skip[b - 1] > skip[b]; --b) std::swap(skip[b - 1], skip[b]);
        // The edge functions stepped in double: integers below 2^53, so the
        // same values as converting the exact int64 ones, and a loop without
        // branches inside each run between skipped pixels.
        double w0 = double(E0(lo, y)), w1 = double(E1(lo, y));
        const double a0 = double(E0.a), a1 = double(E1.a);
        const size_t row = size_t(y) * size_t(width);
        int x = lo;
        for (int k = 0; k <= nskip; ++k) {
            const int end = k < nskip ? skip[k] : hi + 1;
            for (; x < end; ++x) {
                const double b0 = w0 * inv, b1 = w1 * inv;
                visit(row + size_t(x), b0, b1, 1.0 - b0 - b1);
                w0 += a0;
                w1 += a1;
            }
            if (k < nskip) {  // step over the vertex
                ++x;
                w0 += a0;
                w1 += a1;
            }
        }
    });
}

}  // namespace gtri
