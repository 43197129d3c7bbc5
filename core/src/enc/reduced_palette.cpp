#include "enc/reduced_palette.h"

#include <algorithm>
#include <cstring>
#include <numeric>
#include <unordered_map>

namespace gtri {

namespace {

inline uint64_t mix(uint64_t h, uint32_t v) {
    h ^= v;
    return h * 0x100000001B3ull;
}

}  // namespace

bool count_colours(const Image& img, size_t limit, ColourCounts& out) {
    const size_t n = size_t(img.width) * size_t(img.height);
    const int nc = img.channels;
    ColourCounts seen;
    seen.channels = nc;
    seen.labels.resize(n);
    // Hash of the pixel's bits -> the colours with that hash (compared bit for bit).
    std::unordered_map<uint64_t, std::vector<uint32_t>> slots;
    std::vector<uint32_t> bits(static_cast<size_t>(nc));
    for (size_t i = 0; i < n; ++i) {
        uint64_t h = 0xCBF29CE484222325ull;
        for (int c = 0; c < nc; ++c) {
            std::memcpy(&bits[size_t(c)], img.plane(c) + i, 4);
            h = mix(h, bits[size_t(c)]);
        }
        std::vector<uint32_t>& slot = slots[h];
        uint32_t found = UINT32_MAX;
        for (uint32_t k : slot)
            if (std::memcmp(&seen.colours[size_t(k) * nc], bits.data(), size_t(nc) * 4) == 0) found = k;
        if (found == UINT32_MAX) {
            if (seen.size() >= limit) return false;
            found = uint32_t(seen.size());
            for (int c = 0; c < nc; ++c) seen.colours.push_back(img.plane(c)[i]);
            seen.counts.push_back(0);
            slot.push_back(found);
        }
        ++seen.counts[found];
        seen.labels[i] = found;
    }
    // Most frequent first (a stable order: ties by first sight).
    std::vector<uint32_t> order(seen.size()), rank(seen.size());
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(),
                     [&](uint32_t a, uint32_t b) { return seen.counts[a] > seen.counts[b]; });
    out = ColourCounts();
    out.channels = nc;
    for (size_t r = 0; r < order.size(); ++r) {
        rank[order[r]] = uint32_t(r);
        out.counts.push_back(seen.counts[order[r]]);
        for (int c = 0; c < nc; ++c) out.colours.push_back(seen.colours[size_t(order[r]) * nc + c]);
    }
    out.labels.resize(n);
    for (size_t i = 0; i < n; ++i) out.labels[i] = rank[seen.labels[i]];
    return true;
}

double covered_share(const ColourCounts& counts, int k) {
    const size_t take = std::min(counts.size(), size_t(std::max(k, 0)));
    const double covered = std::accumulate(counts.counts.begin(), counts.counts.begin() + ptrdiff_t(take), 0.0);
    const double all = std::accumulate(counts.counts.begin(), counts.counts.end(), 0.0);
    return all > 0 ? covered / all : 1.0;
}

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
