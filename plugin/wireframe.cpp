#include "wireframe.h"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace gtri_plugin {

namespace {

void paint(gtri::Image& img, size_t at, bool sharp) {
    const size_t plane = size_t(img.width) * img.height;
    float* px = img.data.data();
    if (img.channels >= 3) {
        px[at] = 1.0f;
        px[plane + at] = sharp ? 1.0f : 0.0f;
        px[2 * plane + at] = 0.0f;
    } else {
        px[at] = px[at] < 0.5f ? 1.0f : 0.0f;
    }
    if (img.channels == 2 || img.channels == 4) px[size_t(img.channels - 1) * plane + at] = 1.0f;
}

}  // namespace

void draw_wireframe(const gtri::Mesh& mesh, gtri::Image& img, int src_w, int src_h) {
    if (img.channels < 1 || img.data.size() < size_t(img.width) * img.height * img.channels) return;
    if (src_w != img.width || src_h != img.height) {
        gtri::Mesh scaled = mesh;
        const double kx = double(img.width) / src_w, ky = double(img.height) / src_h;
        for (auto& v : scaled.vertices) {
            v[0] = int32_t(std::floor((v[0] + 0.5) * kx));
            v[1] = int32_t(std::floor((v[1] + 0.5) * ky));
        }
        draw_wireframe(scaled, img, img.width, img.height);
        return;
    }
    // Shared edges are walked twice and the contrast colour would flip back:
    // paint each pixel once. Sharp edges first, so they keep their colour.
    std::vector<uint8_t> drawn(size_t(img.width) * img.height, 0);
    const int nv = int(mesh.vertices.size());
    auto line = [&](int a, int b, bool sharp) {
        if (a < 0 || b < 0 || a >= nv || b >= nv) return;
        const auto& p = mesh.vertices[size_t(a)];
        const auto& q = mesh.vertices[size_t(b)];
        // Bresenham, both ends included.
        const int x1 = q[0], y1 = q[1];
        int x = p[0], y = p[1];
        const int dx = std::abs(x1 - x), dy = -std::abs(y1 - y);
        const int sx = x < x1 ? 1 : -1, sy = y < y1 ? 1 : -1;
        int err = dx + dy;
        for (;;) {
            if (x >= 0 && y >= 0 && x < img.width && y < img.height) {
                const size_t at = size_t(y) * img.width + x;
                if (!drawn[at]) {
                    drawn[at] = 1;
                    paint(img, at, sharp);
                }
            }
            if (x == x1 && y == y1) break;
            const int e2 = 2 * err;
            if (e2 >= dy) { err += dy; x += sx; }
            if (e2 <= dx) { err += dx; y += sy; }
        }
    };
    for (const auto& e : mesh.sharp_edges) line(e[0], e[1], true);
    for (const auto& t : mesh.triangles)
        for (int k = 0; k < 3; ++k) line(t[k], t[(k + 1) % 3], false);
}

bool wireframe_requested(int hint) {
    if (hint >= 0) return hint != 0;
    const char* env = std::getenv("GTRI_WIREFRAME");
    return env && *env && std::strcmp(env, "0") != 0;
}

}  // namespace gtri_plugin
