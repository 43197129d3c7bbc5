#include "common/raster.h"

#include "common/parallel.h"

namespace gtri {

std::vector<int32_t> pixel_owners(const TriMesh& m, int w, int h, std::vector<uint8_t>* hits) {
    std::vector<int32_t> owner(size_t(w) * size_t(h), -1);
    if (hits) hits->assign(owner.size(), 0);
    for (size_t t = 0; t < m.tris.size(); ++t)
        raster_triangle(m, int(t), w, [&](size_t p, double, double, double) {
            owner[p] = int32_t(t);
            if (hits && (*hits)[p] < 255) ++(*hits)[p];
        });
    for (size_t v = 0; v < m.vertices.size(); ++v) {
        size_t p = size_t(m.vertices[v][1]) * size_t(w) + size_t(m.vertices[v][0]);
        owner[p] = v < m.vtri.size() ? m.vtri[v] : -1;
        if (hits && (*hits)[p] < 255) ++(*hits)[p];
    }
    return owner;
}

void for_each_triangle_run(const TriMesh& m, int threads, const std::function<void(size_t, size_t)>& run,
                           int scale) {
    const size_t nt = m.tris.size();
    if (threads <= 1 || nt < 2) return run(0, nt);
    // Cut the list into runs of about equal area (the work is per pixel).
    int64_t total = 0;
    for (const auto& T : m.tris) total += orient(m.vertices[size_t(T[0])], m.vertices[size_t(T[1])], m.vertices[size_t(T[2])]);
    // Below 2^15 pixels (twice the area) a thread costs more than it saves.
    if (total < (int64_t(1) << 16) * scale * scale) return run(0, nt);
    std::vector<size_t> cut(1, 0);
    int64_t acc = 0;
    for (size_t t = 0; t < nt && cut.size() < size_t(threads); ++t) {
        const auto& T = m.tris[t];
        acc += orient(m.vertices[size_t(T[0])], m.vertices[size_t(T[1])], m.vertices[size_t(T[2])]);
        if (acc * threads >= total * int64_t(cut.size())) cut.push_back(t + 1);
    }
    cut.push_back(nt);
    parallel_jobs(cut.size() - 1, cut.size() - 1, [&](size_t k) { run(cut[k], cut[k + 1]); });
}

void render_plane(const TriMesh& m, const float* values, int w, int h, float* plane) {
    render_plane(m, m.tris, values, w, h, plane);
}

void render_plane(const TriMesh& m, const std::vector<std::array<int32_t, 3>>& corner, const float* values,
                  int w, int h, float* plane, int threads, int scale) {
    render_planes(m, corner, {values}, w, h, {plane}, threads, scale);
}

void render_planes(const TriMesh& m, const std::vector<std::array<int32_t, 3>>& corner,
                   const std::vector<const float*>& values, int w, int h, const std::vector<float*>& planes,
                   int threads, int scale) {
    const size_t channels = std::min(values.size(), planes.size());
    auto render_range = [&](size_t first, size_t last) {
        for (size_t t = first; t < last; ++t) {
            const auto& T = corner[t];
            // The edge functions as w + k a rather than stepped: the same
            // exact integers, so the same weights as raster_triangle's, in a
            // loop whose pixels do not depend on each other (it vectorises).
            raster_triangle_runs(m, int(t), w, [&](size_t p, int n, double w0, double w1, double a0, double a1, double inv) {
                for (size_t c = 0; c < channels; ++c) {
                    const double v0 = values[c][T[0]], v1 = values[c][T[1]], v2 = values[c][T[2]];
                    float* out = planes[c] + p;
                    for (int k = 0; k < n; ++k) {
                        const double b0 = (w0 + double(k) * a0) * inv, b1 = (w1 + double(k) * a1) * inv;
                        out[k] = float(b0 * v0 + b1 * v1 + (1.0 - b0 - b1) * v2);
                    }
                }
            }, scale);
        }
    };
    // Every pixel belongs to one triangle, so runs of triangles write
    // disjoint pixels. (Below 2^18 samples, a pixel counted once a channel, a
    // second thread costs more than it saves.)
    const bool small = uint64_t(w) * uint64_t(h) * channels < (uint64_t(1) << 18);
    for_each_triangle_run(m, small ? 1 : threads, render_range, scale);
    for (size_t v = 0; v < m.vertices.size(); ++v) {
        const Point& p = m.vertices[v];
        if (on_pixel_centre(p, scale))
            for (size_t c = 0; c < channels; ++c)
                planes[c][size_t(p[1] / scale) * size_t(w) + size_t(p[0] / scale)] = values[c][v];
    }
}

}  // namespace gtri
