// The lattice vertex positions may take (format version 7): every 2^shift-th
// pixel column and row of the coded domain, and its last column and row, so
// that the image corners and borders stay reachable. At low rates a vertex's
// position is a third to a half of its bits; an encoder that keeps its
// vertices on the lattice of shift 1 pays about two bits less a vertex (aloe
// at 0.05 bpp: 6.3 against 8.2) where the mesh does not need single-pixel
// placement. (The adaptive models would learn the empty finest level of such
// a set anyway; coding the lattice saves what that learning costs, about 1.5 %
// of the position bits, and says what the set is.)
#pragma once
#include <algorithm>
#include <cstdint>

#include "common/geometry.h"

namespace gtri {

// Position shifts a file may code (2 raw bits); the encoder uses 0 and 1.
constexpr int kMaxPositionShift = 3;

struct PositionGrid {
    int w = 0, h = 0;  // the coded domain, pixels
    int shift = 0;

    PositionGrid() = default;
    PositionGrid(int width, int height, int s) : w(width), h(height), shift(s) {}

    int step() const { return 1 << shift; }
    // Lattice columns and rows: 0, step, 2 step, ... below w - 1, then w - 1.
    int coarse_w() const { return coarse_extent(w); }
    int coarse_h() const { return coarse_extent(h); }
    bool holds(int x, int y) const { return on_axis(x, w) && on_axis(y, h); }
    // The lattice point nearest (x, y) on each axis (ties upward).
    int32_t nearest(int32_t pixel) const {
        return int32_t(nearest_on_axis(pixel / w, h)) * w + nearest_on_axis(pixel % w, w);
    }
    // Whether the Morton order of lattice points is that of their coarse
    // coordinates: unless the last column or row is off the multiples of
    // the step (its clamp then moves it out of place).
    bool keeps_morton_order() const { return (w - 1) % step() == 0 && (h - 1) % step() == 0; }
    // Lattice point <-> its coarse coordinates (0 .. coarse_w() - 1, ...).
    Point to_coarse(const Point& p) const { return {to_coarse_axis(p[0], w), to_coarse_axis(p[1], h)}; }
    Point to_fine(const Point& c) const { return {to_fine_axis(c[0], w), to_fine_axis(c[1], h)}; }

private:
    int coarse_extent(int n) const { return ((n - 1 + step() - 1) >> shift) + 1; }
    bool on_axis(int v, int n) const { return v == n - 1 || (v & (step() - 1)) == 0; }
    int nearest_on_axis(int v, int n) const {
        const int down = v & ~(step() - 1), up = std::min(down + step(), n - 1);
        return v - down < up - v ? down : up;
    }
    int to_coarse_axis(int v, int n) const { return v == n - 1 ? coarse_extent(n) - 1 : v >> shift; }
    int to_fine_axis(int c, int n) const { return std::min(c << shift, n - 1); }
};

}  // namespace gtri
