// Line edges (format version 5, beyond the paper): one-pixel lines.
//
// A triangle edge, sharp or not, can only put a ramp or a step where the
// image has a thin line (a dark outline one pixel wide between two flat
// regions): a continuous spline spends vertex rows on both sides of it and
// a sharp edge gives one jump, not two. A line edge paints the pixels of the
// edge's digital line -- one pixel per step along its major axis, strictly
// between its end points, at the rounded position -- with a value of its
// own per channel, over whatever the triangles rendered there.
//
// Any interior edge may be a line (flags in interior_edges order, coded as
// the sharp flags are); line values are quantised with their channel's step
// and predicted from the lines that share an end point with them.
#pragma once
#include <cstdint>
#include <vector>

#include "format/coefficient_coder.h"
#include "common/mesh.h"
#include "format/range_coder.h"
#include "common/raster.h"
#include "format/value_snaps.h"
#include "format/wedges.h"

namespace gtri {

// visit(x, y) for every pixel of edge a -> b's line, a != b: for k = 1 ..
// n - 1 (n = the larger of |dx|, |dy|) the pixel k steps along the major
// axis, its minor coordinate k d_minor / n rounded half up. Exact integers.
template <class Visit>
void for_each_line_pixel(const Point& a, const Point& b, Visit&& visit) {
    const int64_t dx = int64_t(b[0]) - a[0], dy = int64_t(b[1]) - a[1];
    const int64_t adx = dx < 0 ? -dx : dx, ady = dy < 0 ? -dy : dy;
    const int64_t n = adx >= ady ? adx : ady;
    for (int64_t k = 1; k < n; ++k) {
        if (adx >= ady)
            visit(int(a[0] + (dx > 0 ? k : -k)), int(a[1] + detail::floor_div(2 * k * dy + n, 2 * n)));
        else
            visit(int(a[0] + detail::floor_div(2 * k * dx + n, 2 * n)), int(a[1] + (dy > 0 ? k : -k)));
    }
}

// The flags. An edge without line pixels (|dx|, |dy| <= 1) has none coded.
// The others' contexts: how far the two end points' values (channel 0,
// primary values q0 in units of step0) lie from the two opposite corners'
// -- a one-pixel line between its end points shows as a valley or ridge --
// and how many lines already touch the end points.
std::vector<int8_t> line_flag_contexts(const TriMesh& mesh, const std::vector<int32_t>& q0, double step0);
bool encode_line_flags(RangeEncoder& rc, const std::vector<Edge>& edges, const std::vector<int8_t>& contexts,
                       size_t vertices, const std::vector<uint8_t>& line);
bool decode_line_flags(RangeDecoder& rc, const std::vector<Edge>& edges, const std::vector<int8_t>& contexts,
                       size_t vertices, std::vector<uint8_t>& line);

// Neighbours for value prediction: line i's lines sharing an end point
// with it. `edges` are interior_edges(mesh), `line` their flags; the graph
// numbers the lines in flag order.
VertexGraph line_graph(const std::vector<Edge>& edges, const std::vector<uint8_t>& line, size_t vertices);

// Paints the lines into planar w x h planes (one per entry of `values`,
// values[c][i] the decoded value of the i-th line in flag order). Later
// lines paint over earlier ones.
void paint_lines(const TriMesh& mesh, const std::vector<Edge>& edges, const std::vector<uint8_t>& line,
                 const std::vector<std::vector<float>>& values, int w, int h, float* planes);

// Encoder: the edges whose line pays. For every interior edge with line
// pixels, the value per channel is the image's mean there, quantised; the
// gain is the drop in squared error against `rendered` (the decoder's
// planes without lines), weight[c] per channel; the line is kept when the
// gain exceeds bit_price * (flag_bits + value_bits per channel).
struct LinePrice {
    std::vector<double> step, weight;  // per coded channel
    std::vector<Snaps> snaps;          // per coded channel, or empty (value_snaps.h)
    double bit_price = 0;              // weighted squared error a bit is worth
    double flag_bits = 0, value_bits = 0;
};
struct LineChoice {
    std::vector<uint8_t> line;                // per interior edge; empty: none
    std::vector<std::vector<int32_t>> values;  // [channel][line]
    size_t lines = 0;
    double gain = 0;  // the error they remove (weighted, each line alone)
};
LineChoice choose_line_edges(const TriMesh& mesh, const std::vector<Edge>& edges,
                             const std::vector<const float*>& image, const float* rendered, int w,
                             int h, const LinePrice& price);

}  // namespace gtri
