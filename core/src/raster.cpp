#include "raster.h"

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

void render_plane(const TriMesh& m, const float* values, int w, int h, float* plane) {
    render_plane(m, m.tris, values, w, h, plane);
}

void render_plane(const TriMesh& m, const std::vector<std::array<int32_t, 3>>& corner, const float* values,
                  int w, int /*h*/, float* plane) {
    for (size_t t = 0; t < m.tris.size(); ++t) {
        const auto& T = corner[t];
        const double v0 = values[T[0]], v1 = values[T[1]], v2 = values[T[2]];
        raster_triangle(m, int(t), w, [&](size_t p, double b0, double b1, double b2) {
            plane[p] = float(b0 * v0 + b1 * v1 + b2 * v2);
        });
    }
    for (size_t v = 0; v < m.vertices.size(); ++v)
        plane[size_t(m.vertices[v][1]) * size_t(w) + size_t(m.vertices[v][0])] = values[v];
}

}  // namespace gtri
