#include "enc/reduced_palette.h"

#include <algorithm>

namespace gtri {

PaletteImage reduced_palette(const ColourCounts& counts, int width, int height, int k) {
    const int nc = counts.channels;
    k = std::clamp(k, 1, std::min(kMaxPaletteColours, int(counts.size())));
    // Each distinct colour's nearest among the first k (itself when it is one).
    std::vector<uint8_t> nearest(counts.size());
    for (size_t i = 0; i < counts.size(); ++i) {
        if (i < size_t(k)) {
            nearest[i] = uint8_t(i);
            continue;
        }
        double best = -1;
        for (int j = 0; j < k; ++j) {
            double d = 0;
            for (int c = 0; c < nc; ++c) {
                const double e = double(counts.colours[i * nc + size_t(c)]) - counts.colours[size_t(j) * nc + size_t(c)];
                d += e * e;
            }
            if (best < 0 || d < best) {
                best = d;
                nearest[i] = uint8_t(j);
            }
        }
    }
    PaletteImage p;
    p.width = width;
    p.height = height;
    p.channels = nc;
    p.colours.assign(counts.colours.begin(), counts.colours.begin() + ptrdiff_t(size_t(k) * nc));
    p.labels.resize(counts.labels.size());
    for (size_t i = 0; i < p.labels.size(); ++i) p.labels[i] = nearest[counts.labels[i]];
    return p;
}

}  // namespace gtri
