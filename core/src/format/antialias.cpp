#include "format/antialias.h"

#include <algorithm>
#include <cstdlib>

#include "common/raster.h"

namespace gtri {

TriMesh fine_mesh(const TriMesh& m, const std::vector<Offset>& offsets) {
    TriMesh f = m;
    for (size_t v = 0; v < f.vertices.size(); ++v) {
        Point& p = f.vertices[v];
        p[0] *= kFineScale;
        p[1] *= kFineScale;
        if (v < offsets.size()) {
            p[0] += kOffsetUnit * offsets[v][0];
            p[1] += kOffsetUnit * offsets[v][1];
        }
    }
    return f;
}

bool fine_mesh_is_positive(const TriMesh& fine) {
    for (const auto& T : fine.tris)
        if (orient(fine.vertices[size_t(T[0])], fine.vertices[size_t(T[1])], fine.vertices[size_t(T[2])]) <= 0)
            return false;
    return true;
}

namespace {
constexpr int64_t kHalf = kFineScale / 2;  // half a pixel, fine
}  // namespace

bool segment_meets_pixel(const Point& p, const Point& q, int64_t x, int64_t y) {
    const int64_t x0 = x * kFineScale - kHalf, x1 = x * kFineScale + kHalf;
    const int64_t y0 = y * kFineScale - kHalf, y1 = y * kFineScale + kHalf;
    if (std::max(p[0], q[0]) < x0 || std::min(p[0], q[0]) > x1) return false;
    if (std::max(p[1], q[1]) < y0 || std::min(p[1], q[1]) > y1) return false;
    // The square's corners all strictly on one side of the line: apart.
    const int64_t dx = int64_t(q[0]) - p[0], dy = int64_t(q[1]) - p[1];
    int pos = 0, neg = 0;
    for (int64_t cx : {x0, x1})
        for (int64_t cy : {y0, y1}) {
            const int64_t o = dx * (cy - p[1]) - dy * (cx - p[0]);
            pos += o > 0;
            neg += o < 0;
        }
    return !(pos == 4 || neg == 4);
}

namespace {
void add_segment_pixels(const Point& p, const Point& q, int w, int h, std::vector<uint32_t>& out) {
    // Pixels whose square meets the segment's bounding box, column by
    // column; the column's rows narrowed to the segment's span over the
    // column's strip (rounded outwards), then the exact test.
    const int64_t xa = std::max<int64_t>(0, detail::ceil_div(std::min(p[0], q[0]) - kHalf, kFineScale));
    const int64_t xb = std::min<int64_t>(w - 1, detail::floor_div(std::max(p[0], q[0]) + kHalf, kFineScale));
    const int64_t dx = int64_t(q[0]) - p[0], dy = int64_t(q[1]) - p[1];
    for (int64_t x = xa; x <= xb; ++x) {
        int64_t lo = std::min(p[1], q[1]), hi = std::max(p[1], q[1]);
        if (dx != 0) {
            // y at the strip's ends, clamped to the segment.
            const int64_t s0 = std::max<int64_t>(x * kFineScale - kHalf, std::min(p[0], q[0]));
            const int64_t s1 = std::min<int64_t>(x * kFineScale + kHalf, std::max(p[0], q[0]));
            const int64_t D = dx > 0 ? dx : -dx;
            const int64_t n0 = (s0 - p[0]) * dy * (dx > 0 ? 1 : -1), n1 = (s1 - p[0]) * dy * (dx > 0 ? 1 : -1);
            lo = p[1] + detail::floor_div(std::min(n0, n1), D);
            hi = p[1] + detail::ceil_div(std::max(n0, n1), D);
        }
        const int64_t ya = std::max<int64_t>(0, detail::ceil_div(lo - kHalf, kFineScale));
        const int64_t yb = std::min<int64_t>(h - 1, detail::floor_div(hi + kHalf, kFineScale));
        for (int64_t y = ya; y <= yb; ++y)
            if (segment_meets_pixel(p, q, x, y)) out.push_back(uint32_t(y * w + x));
    }
}
}  // namespace

std::vector<uint32_t> antialiased_pixels_of_segment(const Point& p, const Point& q, int w, int h) {
    std::vector<uint32_t> out;
    add_segment_pixels(p, q, w, h, out);
    return out;
}

std::vector<uint32_t> antialiased_pixels(const TriMesh& fine, const std::vector<Edge>& edges,
                                         const std::vector<uint8_t>& sharp, int w, int h) {
    std::vector<uint32_t> out;
    for (size_t i = 0; i < edges.size() && i < sharp.size(); ++i)
        if (sharp[i]) add_segment_pixels(fine.vertices[size_t(edges[i][0])], fine.vertices[size_t(edges[i][1])], w, h, out);
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

namespace {
constexpr int kSamples = kSubsamples * kSubsamples;
// Sub-sample s of a pixel at fine offset (kSubOffset[s % 4], kSubOffset[s / 4]).
constexpr int kSubOffset[kSubsamples] = {-3, -1, 1, 3};

}  // namespace

int subsample_dx(int s) { return kSubOffset[s % kSubsamples]; }
int subsample_dy(int s) { return kSubOffset[s / kSubsamples]; }

FineTriangle::FineTriangle(const TriMesh& fine, size_t t) {
    const auto& T = fine.tris[t];
    const Point& A = fine.vertices[size_t(T[0])];
    const Point& B = fine.vertices[size_t(T[1])];
    const Point& C = fine.vertices[size_t(T[2])];
    const Point* P[3] = {&B, &C, &A};
    const Point* Q[3] = {&C, &A, &B};
    for (int k = 0; k < 3; ++k) {
        const detail::EdgeFunction E = detail::edge_function(*P[k], *Q[k]);
        a[k] = E.a;
        b[k] = E.b;
        c[k] = E.c;
        inclusive[k] = fine.nbr[t][size_t(k)] < 0 || detail::owns_edge(*P[k], *Q[k]);
    }
    area2 = orient(A, B, C);
    x0 = std::min({A[0], B[0], C[0]});
    x1 = std::max({A[0], B[0], C[0]});
    y0 = std::min({A[1], B[1], C[1]});
    y1 = std::max({A[1], B[1], C[1]});
}

namespace {
// The rows of antialias_rows (subsamples) and of its centres (centres),
// either or both, into *sub and *centre_out.
void sampled_rows(const TriMesh& fine, const std::vector<std::array<int32_t, 3>>& corner,
                  const std::vector<uint32_t>& pixels, int w, bool subsamples, bool centres, PixelRows* sub,
                  PixelRows* centre_out) {
    // Per pixel of the list and sample (the sub-samples s = 0 .. 15 and
    // the centre s = 16, those asked for), the triangle holding it (-1:
    // outside the image). Every triangle visits the listed pixels its
    // bounding box meets, a row at a time (the list is sorted by row).
    const int s_first = subsamples ? 0 : kSamples, s_end = kSamples + (centres ? 1 : 0);
    const int samples = s_end - s_first;
    auto sample_at = [&](int64_t x, int64_t y, int s, int64_t& sx, int64_t& sy) {
        sx = x * kFineScale + (s < kSamples ? kSubOffset[s % kSubsamples] : 0);
        sy = y * kFineScale + (s < kSamples ? kSubOffset[s / kSubsamples] : 0);
    };
    std::vector<int32_t> owner(pixels.size() * size_t(samples), -1);
    // Where each row's pixels start in the list (rows up to the last listed).
    const size_t rows_listed = pixels.empty() ? 0 : size_t(pixels.back() / uint32_t(w)) + 1;
    std::vector<uint32_t> row_begin(rows_listed + 1, 0);
    for (uint32_t p : pixels) ++row_begin[size_t(p / uint32_t(w)) + 1];
    for (size_t y = 0; y < rows_listed; ++y) row_begin[y + 1] += row_begin[y];
    for (size_t t = 0; t < fine.tris.size(); ++t) {
        const auto& T = fine.tris[t];
        int64_t bx0 = INT64_MAX, bx1 = INT64_MIN, by0 = INT64_MAX, by1 = INT64_MIN;
        for (int k = 0; k < 3; ++k) {
            const Point& v = fine.vertices[size_t(T[size_t(k)])];
            bx0 = std::min<int64_t>(bx0, v[0]);
            bx1 = std::max<int64_t>(bx1, v[0]);
            by0 = std::min<int64_t>(by0, v[1]);
            by1 = std::max<int64_t>(by1, v[1]);
        }
        const int64_t ya = std::max<int64_t>(0, detail::ceil_div(by0 - kHalf, kFineScale));
        const int64_t yb = detail::floor_div(by1 + kHalf, kFineScale);
        const int64_t xa = std::max<int64_t>(0, detail::ceil_div(bx0 - kHalf, kFineScale));
        const int64_t xb = std::min<int64_t>(w - 1, detail::floor_div(bx1 + kHalf, kFineScale));
        const FineTriangle tt(fine, t);
        for (int64_t y = ya; y <= std::min<int64_t>(yb, int64_t(rows_listed) - 1); ++y) {
            const auto row = pixels.begin() + row_begin[size_t(y)], row_end = pixels.begin() + row_begin[size_t(y) + 1];
            if (row == row_end) continue;
            auto it = std::lower_bound(row, row_end, uint32_t(y * w + xa));
            const auto end = std::upper_bound(it, row_end, uint32_t(y * w + xb));
            for (; it != end; ++it) {
                const size_t slot = size_t(it - pixels.begin());
                const int64_t x = int64_t(*it) - y * w;
                // A square wholly outside one edge holds none of its samples.
                bool apart = false;
                for (int k = 0; k < 3 && !apart; ++k)
                    apart = tt.edge(k, x * kFineScale, y * kFineScale) + kHalf * (std::abs(tt.a[k]) + std::abs(tt.b[k])) < 0;
                if (apart) continue;
                for (int s = s_first; s < s_end; ++s) {
                    int64_t sx, sy;
                    sample_at(x, y, s, sx, sy);
                    if (tt.inside(sx, sy)) owner[slot * size_t(samples) + size_t(s - s_first)] = int32_t(t);
                }
            }
        }
    }
    // A centre on a vertex: the rasteriser leaves it to the vertex's value.
    std::vector<std::pair<uint32_t, int32_t>> at_vertex;
    if (centres) {
        for (size_t v = 0; v < fine.vertices.size(); ++v) {
            const Point& p = fine.vertices[v];
            if (on_pixel_centre(p, kFineScale))
                at_vertex.push_back({uint32_t(int64_t(p[1] / kFineScale) * w + p[0] / kFineScale), int32_t(v)});
        }
        std::sort(at_vertex.begin(), at_vertex.end());
    }
    auto build = [&](bool centre_rows) {
        PixelRows rows;
        rows.pixel = pixels;
        rows.start.reserve(pixels.size() + 1);
        rows.unknown.reserve(pixels.size() * 6);
        rows.weight.reserve(pixels.size() * 6);
        const int first_sample = centre_rows ? kSamples : 0, last_sample = centre_rows ? kSamples + 1 : kSamples;
        for (size_t k = 0; k < pixels.size(); ++k) {
            const size_t first = rows.unknown.size();
            auto add = [&](int32_t u, double wgt) {
                for (size_t j = first; j < rows.unknown.size(); ++j)
                    if (rows.unknown[j] == u) {
                        rows.weight[j] += wgt;
                        return;
                    }
                rows.unknown.push_back(u);
                rows.weight.push_back(wgt);
            };
            const auto va =
                centre_rows ? std::lower_bound(at_vertex.begin(), at_vertex.end(), std::make_pair(pixels[k], int32_t(-1)))
                            : at_vertex.end();
            if (va != at_vertex.end() && va->first == pixels[k]) {
                add(va->second, 1.0);
            } else {
                const int64_t y = int64_t(pixels[k]) / w, x = int64_t(pixels[k]) - y * w;
                // The samples by triangle, in order of each triangle's first
                // sample: their count and coordinate sums. Barycentric
                // weights are affine, so a triangle's sum over its samples
                // is its count times the weights at their mean, exactly
                // E(sum x, sum y) = a sum x + b sum y + n c in integers.
                struct Group {
                    int32_t t;
                    int n;
                    int64_t sx, sy;
                };
                Group group[kSamples + 1];
                int groups = 0, count = 0;
                for (int s = first_sample; s < last_sample; ++s) {
                    const int32_t t = owner[k * size_t(samples) + size_t(s - s_first)];
                    if (t < 0) continue;
                    int64_t sx, sy;
                    sample_at(x, y, s, sx, sy);
                    int g = 0;
                    while (g < groups && group[g].t != t) ++g;
                    if (g == groups) group[groups++] = {t, 0, 0, 0};
                    ++group[g].n;
                    group[g].sx += sx;
                    group[g].sy += sy;
                    ++count;
                }
                for (int g = 0; g < groups; ++g) {
                    const FineTriangle tt(fine, size_t(group[g].t));
                    const double n = double(group[g].n);
                    const double inv = 1.0 / (double(tt.area2) * double(count));
                    const int64_t e0 = tt.a[0] * group[g].sx + tt.b[0] * group[g].sy + group[g].n * tt.c[0];
                    const int64_t e1 = tt.a[1] * group[g].sx + tt.b[1] * group[g].sy + group[g].n * tt.c[1];
                    const double b0 = double(e0) * inv, b1 = double(e1) * inv;
                    const auto& C = corner[size_t(group[g].t)];
                    add(C[0], b0);
                    add(C[1], b1);
                    add(C[2], n / double(count) - b0 - b1);
                }
            }
            rows.start.push_back(uint32_t(rows.unknown.size()));
        }
        return rows;
    };
    if (centres) *centre_out = build(true);
    if (subsamples) *sub = build(false);
}
}  // namespace

PixelRows antialias_rows(const TriMesh& fine, const std::vector<std::array<int32_t, 3>>& corner,
                         const std::vector<uint32_t>& pixels, int w, int /*h*/, PixelRows* centres) {
    PixelRows rows;
    sampled_rows(fine, corner, pixels, w, true, centres != nullptr, &rows, centres);
    return rows;
}

PixelRows centre_rows(const TriMesh& fine, const std::vector<std::array<int32_t, 3>>& corner,
                      const std::vector<uint32_t>& pixels, int w, int /*h*/) {
    PixelRows rows;
    sampled_rows(fine, corner, pixels, w, false, true, nullptr, &rows);
    return rows;
}

void apply_rows(const PixelRows& rows, const float* values, float* plane) {
    for (size_t k = 0; k < rows.pixel.size(); ++k) {
        double v = 0;
        for (uint32_t j = rows.start[k]; j < rows.start[k + 1]; ++j) v += rows.weight[j] * double(values[rows.unknown[j]]);
        plane[rows.pixel[k]] = float(v);
    }
}

}  // namespace gtri
