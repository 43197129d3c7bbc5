// Snapped quantiser levels (format version 6, beyond the paper).
//
// A channel's coded values are integers q, decoded as q x step. On images
// of flat colours (vector art, diagrams, masks) a region's colour rarely
// sits on that lattice: at the coarse steps of low rates every flat region
// comes out up to half a step off, over its whole area. A snap moves one
// lattice level to a value of the file's choosing within its cell: level q
// then decodes as (q + offset / 256) x step, offset in -128 .. 127, so the
// levels stay in order and the coded integers, their prediction and their
// models do not change. The encoder snaps the levels nearest to the image's
// most frequent exact values where the error they remove pays for the two
// bytes or so a snap costs.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace gtri {

struct Snap {
    int32_t q = 0;       // the lattice level moved
    int8_t offset = 0;   // its value: (q + offset / 256) x step
    bool operator==(const Snap& o) const { return q == o.q && offset == o.offset; }
};
// A channel's snaps, strictly increasing in q (at most kMaxSnaps).
using Snaps = std::vector<Snap>;
constexpr size_t kMaxSnaps = 4096;
// Coded integers (coefficients, line values, snapped levels) stay within
// +-kMaxCodedValue (the coefficient decoder's bound).
constexpr int64_t kMaxCodedValue = 1073741823;

// The decoded value of level q.
double snapped_value(const Snaps& snaps, double step, int32_t q);

// The level whose decoded value is nearest x (ties to the lower one).
int32_t nearest_level(const Snaps& snaps, double step, double x);

// Encoder: the w x h plane's flat colours: the values of the pixels whose
// 3 x 3 neighbourhood (within the plane) holds that value alone, with how
// many such pixels each has (at least min_pixels), most first. Noise and
// ramps repeat values too, but not over whole neighbourhoods.
struct FrequentValue {
    double value;
    size_t pixels;
};
std::vector<FrequentValue> frequent_values(const float* plane, int w, int h, size_t min_pixels, size_t limit);

// Encoder: the snaps for one channel at `step`: each frequent value, most
// frequent first, moves the level of its cell when that level is still
// free, the levels stay between half a step and 1.5 steps apart (values
// between them keep a level near), and the error it removes from the
// channel's fitted values (fit, each weighted by weight[i], its hat's
// pixel mass: Phi's diagonal) exceeds bit_price times the snap's bits (an
// estimate). A flat region's values sit on its colour; values a coarse
// mesh blends across edges do not, and there a snap buys nothing.
Snaps choose_snaps(const std::vector<FrequentValue>& frequent, double step, const std::vector<double>& fit,
                   const std::vector<double>& weight, double bit_price);

}  // namespace gtri
