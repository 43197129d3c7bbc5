#include "enc/reduced_palette.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace gtri {

namespace {

// Each distinct colour's nearest palette entry (the first on ties).
void assign_nearest(const ColourCounts& counts, const std::vector<double>& palette, int k,
                    std::vector<uint8_t>& nearest) {
    const size_t nc = size_t(counts.channels);
    for (size_t i = 0; i < counts.size(); ++i) {
        double best = -1;
        for (int j = 0; j < k; ++j) {
            double d = 0;
            for (size_t c = 0; c < nc; ++c) {
                const double e = double(counts.colours[i * nc + c]) - palette[size_t(j) * nc + c];
                d += e * e;
            }
            if (best < 0 || d < best) {
                best = d;
                nearest[i] = uint8_t(j);
            }
        }
    }
}

double as_level(double v, int levels) {
    if (!levels) return v;
    return double(float(std::lround(std::clamp(v, 0.0, 1.0) * levels)) / float(levels));
}

}  // namespace

PaletteImage reduced_palette(const ColourCounts& counts, int width, int height, int k, int levels, int iterations) {
    const size_t nc = size_t(counts.channels);
    k = std::clamp(k, 1, std::min(kMaxPaletteColours, int(counts.size())));
    std::vector<double> palette(size_t(k) * nc);
    for (size_t i = 0; i < palette.size(); ++i) palette[i] = as_level(counts.colours[i], levels);
    std::vector<uint8_t> nearest(counts.size());
    assign_nearest(counts, palette, k, nearest);
    // Lloyd's iterations: each colour to the (count-weighted) mean of the
    // distinct colours it takes, then every one to its nearest again.
    std::vector<double> sum(palette.size());
    std::vector<double> weight(static_cast<size_t>(k));
    for (int it = 0; it < iterations; ++it) {
        std::fill(sum.begin(), sum.end(), 0.0);
        std::fill(weight.begin(), weight.end(), 0.0);
        for (size_t i = 0; i < counts.size(); ++i) {
            const size_t j = nearest[i];
            weight[j] += counts.counts[i];
            for (size_t c = 0; c < nc; ++c) sum[j * nc + c] += double(counts.counts[i]) * counts.colours[i * nc + c];
        }
        for (size_t j = 0; j < size_t(k); ++j)
            if (weight[j] > 0)
                for (size_t c = 0; c < nc; ++c) palette[j * nc + c] = as_level(sum[j * nc + c] / weight[j], levels);
        std::vector<uint8_t> before = nearest;
        assign_nearest(counts, palette, k, nearest);
        if (nearest == before) break;
    }
    PaletteImage p;
    p.width = width;
    p.height = height;
    p.channels = int(nc);
    p.colours.resize(palette.size());
    for (size_t i = 0; i < palette.size(); ++i) p.colours[i] = float(palette[i]);
    p.labels.resize(counts.labels.size());
    for (size_t i = 0; i < p.labels.size(); ++i) p.labels[i] = nearest[counts.labels[i]];
    return p;
}

}  // namespace gtri
