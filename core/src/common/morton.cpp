#include "common/morton.h"

#include <algorithm>
#include <utility>

namespace gtri {

namespace {
// The bits of v spread to the even positions of a 64-bit word.
uint64_t spread_bits(uint32_t v) {
    uint64_t x = v;
    x = (x | (x << 16)) & 0x0000FFFF0000FFFFull;
    x = (x | (x << 8)) & 0x00FF00FF00FF00FFull;
    x = (x | (x << 4)) & 0x0F0F0F0F0F0F0F0Full;
    x = (x | (x << 2)) & 0x3333333333333333ull;
    x = (x | (x << 1)) & 0x5555555555555555ull;
    return x;
}
}  // namespace

uint64_t morton_key(const Point& p) {
    // (Coordinates are below 2^31: 31 bits each.)
    return spread_bits(uint32_t(p[0]) & 0x7FFFFFFFu) | (spread_bits(uint32_t(p[1]) & 0x7FFFFFFFu) << 1);
}

void sort_canonical(std::vector<Point>& pts) {
    // Keys computed once: the comparisons of a sort would each compute two.
    std::vector<std::pair<uint64_t, Point>> keyed(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) keyed[i] = {morton_key(pts[i]), pts[i]};
    std::sort(keyed.begin(), keyed.end(),
              [](const std::pair<uint64_t, Point>& a, const std::pair<uint64_t, Point>& b) { return a.first < b.first; });
    for (size_t i = 0; i < pts.size(); ++i) pts[i] = keyed[i].second;
    pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
}

}  // namespace gtri
