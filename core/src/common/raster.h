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

#include "common/mesh.h"

namespace gtri {

// Calls span(y, lo, hi) for every row y of triangle A, B, C (counter-
// clockwise, positive area) with the pixel centres lo..hi inside it; edge k
// (opposite vertex k: B->C, C->A, A->B) counts its own pixels when
// inclusive[k]. Exact integer arithmetic. `scale` > 1: the corners are in
// units of 1/scale pixel (sub-pixel vertices, antialias.h); the spans are
// still of whole pixels.
template <class Span>
void triangle_spans(const Point& A, const Point& B, const Point& C, const bool inclusive[3], Span&& span,
                    int scale = 1);

// Calls visit(pixel_index, w0, w1, w2) for every non-vertex pixel centre inside
// triangle t, with barycentric weights of the triangle's vertices 0, 1, 2.
// (`scale` in all of these: m's vertices are in 1/scale pixel units; a
// vertex off the pixel centres is no vertex pixel, its pixel is rastered.)
template <class Visit>
void raster_triangle(const TriMesh& m, int t, int width, Visit&& visit, int scale = 1);

// The same pixels as raster_triangle, as runs along a row: run(p, n, e0, e1,
// a0, a1, inv) for pixels p .. p + n - 1 (n >= 1), whose weights of vertices
// 0 and 1 are (e0 + k a0) inv and (e1 + k a1) inv at pixel p + k (e0, e1,
// a0, a1 integers held exactly in doubles). For sums over a triangle that
// have a closed form along a run.
template <class Run>
void raster_triangle_runs(const TriMesh& m, int t, int width, Run&& run, int scale = 1);

// Calls run(first, last) on runs of m's triangles of about equal area, on up
// to `threads` threads (one run on the caller's). For per-triangle work whose
// results depend only on the triangle: the same results for any count.
// Meshes under 2^15 pixels run on the caller's thread alone.
void for_each_triangle_run(const TriMesh& m, int threads, const std::function<void(size_t, size_t)>& run,
                           int scale = 1);

// Every pixel of a w x h image -> its triangle (for tests and diagnostics).
std::vector<int32_t> pixel_owners(const TriMesh& m, int w, int h, std::vector<uint8_t>* hits = nullptr);

// Renders the piecewise-linear spline with vertex values `values` (one per
// vertex) into `plane` (w x h).
void render_plane(const TriMesh& m, const float* values, int w, int h, float* plane);
// The same with one value per corner unknown: corner[t][k] indexes `values`
// (wedges.h); a vertex's own pixel takes values[vertex] (its primary value).
// `threads` > 1 splits a large image between threads (the same pixels).
void render_plane(const TriMesh& m, const std::vector<std::array<int32_t, 3>>& corner, const float* values,
                  int w, int h, float* plane, int threads = 1, int scale = 1);
// Every channel at once: values[c] and planes[c] for c < channels (each
// plane w x h), the same pixels as render_plane on each channel (one
// rasterisation of the mesh instead of one a channel).
void render_planes(const TriMesh& m, const std::vector<std::array<int32_t, 3>>& corner,
                   const std::vector<const float*>& values, int w, int h, const std::vector<float*>& planes,
                   int threads = 1, int scale = 1);
// Whether vertex coordinate p (in 1/scale pixel units) is a pixel centre.
inline bool on_pixel_centre(const Point& p, int scale) { return p[0] % scale == 0 && p[1] % scale == 0; }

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
// The linear interpolant of values va, vb, vc at the corners of a triangle
// whose edge functions (edge k opposite corner k) are E and whose doubled
// area is 1 / inv: value(x, y) = gx x + gy y + g0.
struct AffineInterpolant {
    double gx, gy, g0;
};
inline AffineInterpolant affine_interpolant(const EdgeFunction E[3], double va, double vb, double vc, double inv) {
    return {(double(E[0].a) * va + double(E[1].a) * vb + double(E[2].a) * vc) * inv,
            (double(E[0].b) * va + double(E[1].b) * vb + double(E[2].b) * vc) * inv,
            (double(E[0].c) * va + double(E[1].c) * vb + double(E[2].c) * vc) * inv};
}
}  // namespace detail

template <class Span>
void triangle_spans(const Point& A, const Point& B, const Point& C, const bool inclusive[3], Span&& span, int scale) {
    // E_k(x, y) = a x + b y + c, positive inside. Each edge with a != 0
    // bounds x on a row by floor or ceil of N(y) / D (D = |a| > 0), N affine
    // in y: its quotient and remainder are stepped from row to row (exact,
    // and no division per row; the triangles are small, so rows are short).
    // (At scale s the edge function of pixel (x, y) is a s x + b s y + c.)
    detail::EdgeFunction E[3] = {detail::edge_function(B, C), detail::edge_function(C, A),
                                 detail::edge_function(A, B)};
    for (auto& e : E) {
        e.a *= scale;
        e.b *= scale;
    }
    const int ymin = int(detail::ceil_div(std::min({A[1], B[1], C[1]}), scale));
    const int ymax = int(detail::floor_div(std::max({A[1], B[1], C[1]}), scale));
    const int xmin = int(detail::ceil_div(std::min({A[0], B[0], C[0]}), scale));
    const int xmax = int(detail::floor_div(std::max({A[0], B[0], C[0]}), scale));
    struct Bound {
        int kind = 0;                     // 0: a == 0 (a row test), 1: lower bound (a > 0), 2: upper bound (a < 0)
        bool inclusive = false;
        int64_t D = 1, q = 0, r = 0;      // N(y) = q D + r, 0 <= r < D
        int64_t dq = 0, dr = 0;           // N(y + 1) - N(y) = dq D + dr, 0 <= dr < D
        int64_t b = 0, c = 0;             // kind 0: the row's value b y + c
    } bd[3];
    for (int k = 0; k < 3; ++k) {
        Bound& o = bd[k];
        o.inclusive = inclusive[k];
        o.b = E[k].b;
        o.c = E[k].c;
        if (E[k].a == 0) {
            o.kind = 0;
            continue;
        }
        o.kind = E[k].a > 0 ? 1 : 2;
        o.D = E[k].a > 0 ? E[k].a : -E[k].a;
        // a > 0: x > N / a with N = -(b y + c); a < 0: x < N / |a| with N = b y + c.
        const int64_t N0 = o.kind == 1 ? -(E[k].b * ymin + E[k].c) : E[k].b * ymin + E[k].c;
        const int64_t dN = o.kind == 1 ? -E[k].b : E[k].b;
        o.q = detail::floor_div(N0, o.D);
        o.r = N0 - o.q * o.D;
        o.dq = detail::floor_div(dN, o.D);
        o.dr = dN - o.dq * o.D;
    }
    for (int y = ymin; y <= ymax; ++y) {
        int64_t lo = xmin, hi = xmax;
        for (int k = 0; k < 3; ++k) {
            Bound& o = bd[k];
            if (o.kind == 0) {
                const int64_t v = o.b * y + o.c;
                if (v < 0 || (v == 0 && !o.inclusive)) { lo = 1; hi = 0; }
                continue;
            }
            // ceil(N / D) = q + (r != 0); floor(N / D) = q.
            if (o.kind == 1) lo = std::max(lo, o.inclusive ? o.q + (o.r != 0) : o.q + 1);
            else hi = std::min(hi, o.inclusive ? o.q : o.q + (o.r != 0) - 1);
            o.q += o.dq;
            o.r += o.dr;
            if (o.r >= o.D) {
                o.r -= o.D;
                ++o.q;
            }
        }
        if (lo <= hi) span(y, int(lo), int(hi));
    }
}

template <class Run>
void raster_triangle_runs(const TriMesh& m, int t, int width, Run&& run, int scale) {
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
    detail::EdgeFunction E0 = detail::edge_function(B, C), E1 = detail::edge_function(C, A);
    E0.a *= scale;
    E0.b *= scale;
    E1.a *= scale;
    E1.b *= scale;
    bool inclusive[3];
    for (int k = 0; k < 3; ++k) inclusive[k] = m.nbr[size_t(t)][size_t(k)] < 0 || detail::owns_edge(*P[k], *Q[k]);
    const double inv = 1.0 / double(area2);
    const double a0 = double(E0.a), a1 = double(E1.a);
    triangle_spans(
        A, B, C, inclusive,
        [&](int y, int lo, int hi) {
        // The triangle's own vertices on this row are skipped. A vertex is
        // an extreme point of the triangle, so on its row it can only be an
        // end of the span: trimming the ends leaves one run a row.
        for (const Point* V : {&A, &B, &C}) {
            if ((*V)[1] != y * scale || (*V)[0] % scale != 0) continue;
            if ((*V)[0] == lo * scale) ++lo;
            else if ((*V)[0] == hi * scale) --hi;
        }
        // (Edge functions below 2^53: exact in double.)
        if (lo <= hi) run(size_t(y) * size_t(width) + size_t(lo), hi - lo + 1, double(E0(lo, y)), double(E1(lo, y)), a0, a1, inv);
        },
        scale);
}

template <class Visit>
void raster_triangle(const TriMesh& m, int t, int width, Visit&& visit, int scale) {
    raster_triangle_runs(
        m, t, width, [&](size_t p, int n, double w0, double w1, double a0, double a1, double inv) {
        // The edge functions stepped in double: integers below 2^53, so the
        // same values as converting the exact int64 ones, and a loop without
        // branches.
        for (int k = 0; k < n; ++k) {
            const double b0 = w0 * inv, b1 = w1 * inv;
            visit(p + size_t(k), b0, b1, 1.0 - b0 - b1);
            w0 += a0;
            w1 += a1;
        }
        },
        scale);
}

}  // namespace gtri
