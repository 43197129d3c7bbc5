#include "format/value_snaps.h"

#include <algorithm>
#include <cmath>

namespace gtri {

namespace {
const Snap* find_snap(const Snaps& snaps, int32_t q) {
    auto it = std::lower_bound(snaps.begin(), snaps.end(), q, [](const Snap& s, int32_t v) { return s.q < v; });
    return it != snaps.end() && it->q == q ? &*it : nullptr;
}
// A snap costs its offset byte and its level's distance from the last one
// (a varint, usually one byte).
constexpr double kSnapBits = 14.0;
}  // namespace

double snapped_value(const Snaps& snaps, double step, int32_t q) {
    const Snap* s = snaps.empty() ? nullptr : find_snap(snaps, q);
    return (double(q) + (s ? double(s->offset) / 256.0 : 0.0)) * step;
}

int32_t nearest_level(const Snaps& snaps, double step, double x) {
    // Level q decodes within [q - 1/2, q + 1/2) steps, so the nearest is
    // the rounded one or a neighbour.
    const double t = std::clamp(std::floor(x / step + 0.5), -double(kMaxCodedValue), double(kMaxCodedValue));
    const int32_t q0 = int32_t(t);
    int32_t best = q0;
    double best_d = std::fabs(snapped_value(snaps, step, q0) - x);
    if (snaps.empty()) return best;
    for (int32_t q : {q0 - 1, q0 + 1}) {
        const double d = std::fabs(snapped_value(snaps, step, q) - x);
        if (d < best_d || (d == best_d && q < best)) {
            best_d = d;
            best = q;
        }
    }
    return best;
}

std::vector<FrequentValue> frequent_values(const float* plane, int w, int h, size_t min_pixels, size_t limit) {
    std::vector<float> flat;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float v = plane[size_t(y) * size_t(w) + size_t(x)];
            bool alone = std::isfinite(v);
            for (int dy = -1; dy <= 1 && alone; ++dy)
                for (int dx = -1; dx <= 1 && alone; ++dx) {
                    const int xx = x + dx, yy = y + dy;
                    if (xx >= 0 && yy >= 0 && xx < w && yy < h && plane[size_t(yy) * size_t(w) + size_t(xx)] != v)
                        alone = false;
                }
            if (alone) flat.push_back(v);
        }
    std::sort(flat.begin(), flat.end());
    std::vector<FrequentValue> out;
    for (size_t i = 0; i < flat.size();) {
        size_t j = i;
        while (j < flat.size() && flat[j] == flat[i]) ++j;
        if (j - i >= min_pixels) out.push_back({double(flat[i]), j - i});
        i = j;
    }
    std::stable_sort(out.begin(), out.end(), [](const FrequentValue& a, const FrequentValue& b) { return a.pixels > b.pixels; });
    if (out.size() > limit) out.resize(limit);
    return out;
}

Snaps choose_snaps(const std::vector<FrequentValue>& frequent, double step, const std::vector<double>& fit,
                   const std::vector<double>& weight, double bit_price) {
    Snaps snaps;
    if (frequent.empty() || fit.empty()) return snaps;
    // The fitted values by lattice cell.
    struct Entry {
        double cell, fit, weight;
    };
    std::vector<Entry> by_cell;
    for (size_t i = 0; i < fit.size(); ++i)
        if (std::isfinite(fit[i])) by_cell.push_back({std::floor(fit[i] / step + 0.5), fit[i], i < weight.size() ? weight[i] : 1.0});
    std::sort(by_cell.begin(), by_cell.end(), [](const Entry& a, const Entry& b) { return a.cell < b.cell; });
    for (const FrequentValue& f : frequent) {
        if (snaps.size() >= kMaxSnaps) break;
        const double t = f.value / step;
        if (!(std::fabs(t) < double(kMaxCodedValue))) continue;
        const int32_t q = int32_t(std::floor(t + 0.5));
        if (std::any_of(snaps.begin(), snaps.end(), [&](const Snap& s) { return s.q == q; })) continue;
        const int offset = int(std::clamp(std::lround((t - double(q)) * 256.0), -128L, 127L));
        // Its neighbours' levels (in steps), snapped or not.
        double below = double(q - 1), above = double(q + 1);
        for (const Snap& s : snaps) {
            if (s.q == q - 1) below += double(s.offset) / 256.0;
            if (s.q == q + 1) above += double(s.offset) / 256.0;
        }
        const double at = double(q) + double(offset) / 256.0;
        if (at - below < 0.5 || above - at < 0.5 || at - below > 1.5 || above - at > 1.5) continue;
        // The error the snap removes from the values of its cell, each
        // taking the nearest of the moved level and its neighbours.
        auto first = std::lower_bound(by_cell.begin(), by_cell.end(), double(q),
                                      [](const Entry& e, double c) { return e.cell < c; });
        double gain = 0;
        for (auto it = first; it != by_cell.end() && it->cell == double(q); ++it) {
            const double x = it->fit / step;
            const double before = (x - double(q)) * (x - double(q));
            const double after = std::min({(x - at) * (x - at), (x - below) * (x - below), (x - above) * (x - above)});
            gain += it->weight * (before - after) * step * step;
        }
        if (gain <= bit_price * kSnapBits) continue;
        snaps.push_back({q, int8_t(offset)});
    }
    std::sort(snaps.begin(), snaps.end(), [](const Snap& a, const Snap& b) { return a.q < b.q; });
    return snaps;
}

}  // namespace gtri
