// The 'P' chunk: what the decoder needs to rebuild mesh and coefficients.
//   varint V, varint K, varint B, u8 step index per coded channel,
//   (version 6) each channel's snapped levels (value_snaps.h),
//   then one range-coded stream: positions, flips, coefficients.
#pragma once
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "gtri/codec.h"
#include "format/antialias.h"
#include "format/flip_coder.h"
#include "common/mesh.h"
#include "format/range_coder.h"
#include "format/value_snaps.h"
#include "format/wedges.h"

namespace gtri {

struct Payload {
    int grid_w = 0, grid_h = 0;                   // the coded domain (>= 2 x 2)
    std::vector<Point> vertices;                  // canonical (Morton) order
    int position_prior = -1;                      // version 3: choose_position_prior(vertices), -1 to find it
    int position_shift = 0;                       // version 7: the vertices' lattice (position_grid.h)
    FlipRounds flip_rounds;                       // connectivity (flip_coder.h)
    uint64_t flip_count = 0;                      // flips in those rounds
    uint32_t boundary_vertices = 0;
    std::vector<uint8_t> step_index;              // per coded channel
    // Version 6: per coded channel its snapped levels (value_snaps.h);
    // empty: none anywhere (the plain lattice).
    std::vector<Snaps> snaps;
    std::vector<std::vector<int32_t>> values;     // [channel][unknown] (wedges.h)
    // Version 2: one flag per interior edge of the coded mesh (wedges.h);
    // empty in version 1, where every unknown is a vertex.
    std::vector<uint8_t> sharp;
    // Version 9, with sharp edges: the sharp edges anti-aliased and the
    // vertices that end them off their pixels by `offsets` (antialias.h;
    // one per vertex, or empty for none).
    bool antialias = false;
    std::vector<Offset> offsets;
    // Version 5: one flag per interior edge, the line edges (line_edges.h);
    // empty: none. line_values[channel][line], lines in flag order.
    std::vector<uint8_t> line;
    std::vector<std::vector<int32_t>> line_values;
    // Filled by read_payload: the bits each section took as the decoder read
    // them (to a byte; the bench's "where the bits go"). Positions include
    // the prefix; sharp edges include the anti-aliasing and offsets.
    struct ReadBits {
        size_t positions = 0, connectivity = 0, sharp_edges = 0, coefficients = 0, lines = 0;
    } read_bits;
};

struct PayloadPrefix {
    uint64_t vertices = 0, flips = 0, boundary = 0;
};

inline double step_from_index(uint8_t q) { return std::exp2(double(q) / 16.0 - 16.0); }

// The decoded value of channel c's coded integer q in payload p.
inline double payload_value(const Payload& p, size_t c, int32_t q) {
    const double step = step_from_index(p.step_index[c]);
    return c < p.snaps.size() ? snapped_value(p.snaps[c], step, q) : double(q) * step;
}

// Coded sizes in bits of the three sections (estimates from the coder state).
struct PayloadBits {
    size_t positions = 0, connectivity = 0, coefficients = 0, sharp_edges = 0, lines = 0;
};

// `dt` is the Delaunay triangulation of payload.vertices; it ends as the
// coded mesh. Returns false if a flip is not applicable (a bug upstream).
// `version` 2 codes p.sharp after the flips (FORMAT.md); 1 requires it empty;
// 3 codes it after one bit that says whether it is empty (and the positions
// with the version 3 contexts); 5 adds the line edges after the coefficients
// (one bit, then, if set, their flags and values).
bool write_payload(const Payload& p, int version, TriMesh& dt, std::vector<uint8_t>& out, PayloadBits* bits = nullptr);

// The same in two parts. The stream's head (positions, flips) depends only
// on the mesh, so an encoder trying several quantiser steps on one mesh codes
// it once and resumes from it: write_payload_head turns `dt` into the coded
// mesh and keeps the coder's state; write_payload_tail writes the whole
// payload (counts, steps, the head, sharp edges, coefficients) from it.
// `graph`, if given, must be unknown_graph(build_wedges(coded, p.sharp)).
struct PayloadHead {
    uint64_t vertices = 0;
    size_t position_bytes = 0, flip_bytes = 0;  // coder size estimates after each section
    RangeEncoder::Snapshot coder;
};
bool write_payload_head(const Payload& p, int version, TriMesh& dt, PayloadHead& head);
bool write_payload_tail(const Payload& p, int version, const TriMesh& coded, const PayloadHead& head,
                        std::vector<uint8_t>& out, PayloadBits* bits = nullptr, const VertexGraph* graph = nullptr);

Status read_payload_prefix(const uint8_t* data, size_t size, int grid_w, int grid_h, int channels,
                           PayloadPrefix& prefix);
// Full parse: positions, Delaunay, flips, coefficients. `mesh` receives the
// coded triangulation, `wedges` (optional) its wedges (for render_payload).
// threads > 1: a large vertex set is triangulated on a second thread while
// its positions are decoded. `second_core_idle`, if set, is called once
// when the rest of the reading leaves that core idle (once the positions
// are decoded and hold the image's corners, or once such a triangulation
// stands): the decoder gives it other work there.
Status read_payload(const uint8_t* data, size_t size, int version, int grid_w, int grid_h, int channels,
                    Payload& p, TriMesh& mesh, Wedges* wedges = nullptr, int threads = 1,
                    const std::function<void()>& second_core_idle = nullptr);


// Reconstruction: the dequantised values of every channel rendered on
// `mesh` into planar grid_w x grid_h planes (what the decoder shows).
// `wedges`, if given, must be build_wedges(mesh, p.sharp).
std::vector<float> render_payload(const TriMesh& mesh, const Payload& p, const Wedges* wedges = nullptr,
                                  int threads = 1);
// The same into `planes` (grid_w x grid_h x channels floats, every one written).
void render_payload(const TriMesh& mesh, const Payload& p, const Wedges* wedges, int threads, float* planes);
// The same spline read at another size: out_w x out_h planes over the same
// image, each pixel the mean of the spline over its footprint
// (area_raster.h). Anti-aliased sharp edges need nothing more (the mean is
// the exact area mix the file's 4 x 4 sub-samples approximate); a line
// edge's pixels count as squares of the line's value, as render_payload
// paints them.
void render_payload_area(const TriMesh& mesh, const Payload& p, const Wedges* wedges, int out_w, int out_h,
                         int threads, float* planes);
// The box-filtered decode of the shown_w x shown_h top left of the coded
// domain (the image, without padding) at out_w <= shown_w by out_h <=
// shown_h (box_raster.h): render_payload's pixels averaged over each
// output pixel's footprint, without rendering them.
void render_payload_box(const TriMesh& mesh, const Payload& p, const Wedges* wedges, int shown_w, int shown_h,
                        int out_w, int out_h, int threads, float* planes);

}  // namespace gtri
