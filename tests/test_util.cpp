#include "test_util.h"

#include <algorithm>

namespace gtri_test {

double psnr(const gtri::Image& a, const gtri::Image& b) {
    double se = 0;
    for (size_t i = 0; i < a.data.size(); ++i) {
        double d = double(a.data[i]) - double(b.data[i]);
        se += d * d;
    }
    double mse = se / double(a.data.size());
    return mse > 0 ? 10 * std::log10(1.0 / mse) : 99.0;
}

double psnr_8bit(const gtri::Image& decoded, const gtri::Image& ref) {
    gtri::Image q = decoded;
    for (float& v : q.data) v = float(std::lround(std::min(1.0f, std::max(0.0f, v)) * 255.0f)) / 255.0f;
    return psnr(q, ref);
}

gtri::Image disc_image(int w, int h) {
    return make_image(w, h, 1, [&](int x, int y, int) {
        double dx = x - w * 0.45, dy = y - h * 0.55;
        double r = std::sqrt(dx * dx + dy * dy);
        double bg = 0.2 + 0.1 * x / double(w);
        return float(r < 0.3 * std::min(w, h) ? 0.85 : bg);
    });
}

gtri::Image oblique_edge_image(int w, int h, double angle_deg, double offset) {
    const double a = angle_deg * M_PI / 180.0;
    const double nx = -std::sin(a), ny = std::cos(a);
    return make_image(w, h, 1, [&](int x, int y, int) {
        double s = (x - w / 2.0) * nx + (y - h / 2.0) * ny - offset;
        return float(s > 0 ? 0.8 : 0.2);
    });
}

gtri::TriMesh storage_shuffled(const gtri::TriMesh& m, std::mt19937& rng) {
    gtri::TriMesh out;
    out.vertices = m.vertices;
    out.tris = m.tris;
    std::shuffle(out.tris.begin(), out.tris.end(), rng);
    for (auto& t : out.tris) std::rotate(t.begin(), t.begin() + rng() % 3, t.end());
    if (!out.build_adjacency()) out.tris.clear();
    return out;
}

}  // namespace gtri_test
