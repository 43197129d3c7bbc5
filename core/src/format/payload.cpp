#include "format/payload.h"

#include "common/area_raster.h"
#include "common/box_raster.h"
#include "common/huge_pages.h"

#include <algorithm>
#include <memory>
#include <system_error>

#include "common/byte_io.h"
#include "format/coefficient_coder.h"
#include "common/delaunay.h"
#include "format/flip_coder.h"
#include "format/line_edges.h"
#include "format/position_coder.h"
#include "common/raster.h"
#include "format/sharp_edge_coder.h"
#include "format/subpixel_coder.h"
#include "format/wedges.h"

namespace gtri {

namespace {
// The vertex count from which the decoder's triangulation runs beside the
// positions' decoding. Below it the thread costs more than it saves: 14709
// vertices (1024²) decoded in 0.0306 s against 0.0272 s serially, 32210
// (2048²) 0.0672 against 0.0690; 130122 (4096²) 0.297 against 0.325.
constexpr uint64_t kStreamingVertices = uint64_t(1) << 16;
}  // namespace

bool write_payload_head(const Payload& p, int version, TriMesh& dt, PayloadHead& head) {
    std::vector<uint8_t> stream;
    RangeEncoder rc(stream);
    if (version < 7 && p.position_shift != 0) return false;
    if (!encode_positions(rc, p.vertices, p.grid_w, p.grid_h, version >= 3, p.position_prior,
                          version >= 7 ? p.position_shift : -1))
        return false;
    head.vertices = p.vertices.size();
    head.position_bytes = rc.bytes_so_far();
    if (!encode_flip_rounds(rc, dt, p.flip_rounds, flip_visit_for_version(version))) return false;
    head.flip_bytes = rc.bytes_so_far();
    head.coder = rc.snapshot();
    return true;
}

bool write_payload_tail(const Payload& p, int version, const TriMesh& coded, const PayloadHead& head,
                        std::vector<uint8_t>& out, PayloadBits* bits, const VertexGraph* graph) {
    if (version < 2 && !p.sharp.empty()) return false;
    const bool any_snap = std::any_of(p.snaps.begin(), p.snaps.end(), [](const Snaps& s) { return !s.empty(); });
    if (version < 6 && any_snap) return false;
    if (!p.snaps.empty() && p.snaps.size() != p.step_index.size()) return false;
    ByteWriter w(out);
    w.varint(head.vertices);
    w.varint(p.flip_count);
    w.varint(p.boundary_vertices);
    for (uint8_t q : p.step_index) w.u8(q);
    if (version >= 6) {
        for (size_t c = 0; c < p.step_index.size(); ++c) {
            static const Snaps kNone;
            const Snaps& s = c < p.snaps.size() ? p.snaps[c] : kNone;
            if (s.size() > kMaxSnaps) return false;
            w.varint(s.size());
            for (size_t k = 0; k < s.size(); ++k) {
                if (k == 0) {
                    // zigzag: 0, -1, 1, -2, ... -> 0, 1, 2, 3, ...
                    const int64_t q = s[0].q;
                    w.varint(q >= 0 ? uint64_t(q) * 2 : uint64_t(-q) * 2 - 1);
                } else {
                    if (s[k].q <= s[k - 1].q) return false;
                    w.varint(uint64_t(int64_t(s[k].q) - s[k - 1].q - 1));
                }
                w.u8(uint8_t(s[k].offset));
            }
        }
    }
    const size_t stream_start = out.size();
    RangeEncoder rc(out, head.coder);
    std::vector<uint8_t> sharp;
    std::vector<Edge> edges;  // interior_edges(coded), listed once if needed
    // Version 3 opens the section with one raw bit: any sharp edge at all.
    const bool any_sharp = !p.sharp.empty();
    if (version >= 3) rc.encode_direct(any_sharp ? 1u : 0u, 1);
    if (version == 2 || (version >= 3 && any_sharp)) {
        edges = interior_edges(coded);
        if (p.sharp.size() != edges.size()) return false;
        encode_sharp_flags(rc, edges, coded.vertices.size(), p.sharp);
        sharp = p.sharp;
    }
    if ((p.antialias || !p.offsets.empty()) && (version < 9 || !any_sharp)) return false;
    if (version >= 9 && any_sharp) {
        rc.encode_direct(p.antialias ? 1u : 0u, 1);
        if (p.antialias && !encode_offsets(rc, coded.vertices,
                                           offset_candidates(coded.vertices, edges, p.sharp, p.grid_w, p.grid_h),
                                           p.grid_w, p.grid_h, p.offsets))
            return false;
    }
    const size_t after_sharp = rc.bytes_so_far();
    VertexGraph built;
    if (!graph) {
        built = unknown_graph(build_wedges(coded, sharp));
        graph = &built;
    }
    const size_t unknowns = graph->start.empty() ? 0 : graph->start.size() - 1;
    for (const auto& ch : p.values) {
        if (ch.size() != unknowns) return false;
        encode_coefficients(rc, *graph, ch);
    }
    const size_t after_coefficients = rc.bytes_so_far();
    if (version < 5 && !p.line.empty()) return false;
    if (version >= 5) {
        const bool any_line = !p.line.empty();
        rc.encode_direct(any_line ? 1u : 0u, 1);
        if (any_line) {
            if (edges.empty()) edges = interior_edges(coded);
            if (p.line.size() != edges.size() || p.line_values.size() != p.values.size()) return false;
            const size_t lines = size_t(std::count_if(p.line.begin(), p.line.end(), [](uint8_t b) { return b != 0; }));
            if (!encode_line_flags(rc, edges,
                                   line_flag_contexts(coded, p.values[0], step_from_index(p.step_index[0])),
                                   coded.vertices.size(), p.line))
                return false;
            const VertexGraph lg = line_graph(edges, p.line, coded.vertices.size());
            for (const auto& ch : p.line_values) {
                if (ch.size() != lines) return false;
                encode_coefficients(rc, lg, ch);
            }
        }
    }
    rc.finish();
    if (bits) {
        bits->positions = head.position_bytes * 8;
        bits->connectivity = (head.flip_bytes - head.position_bytes) * 8;
        bits->sharp_edges = (after_sharp - head.flip_bytes) * 8;
        const size_t total = out.size() - stream_start;
        bits->coefficients = after_coefficients > after_sharp ? (after_coefficients - after_sharp) * 8 : 0;
        bits->lines = total > after_coefficients ? (total - after_coefficients) * 8 : 0;
    }
    return true;
}

bool write_payload(const Payload& p, int version, TriMesh& dt, std::vector<uint8_t>& out, PayloadBits* bits) {
    PayloadHead head;
    return write_payload_head(p, version, dt, head) && write_payload_tail(p, version, dt, head, out, bits);
}

Status read_payload_prefix(const uint8_t* data, size_t size, int grid_w, int grid_h, int channels,
                           PayloadPrefix& prefix) {
    ByteReader r(data, size);
    prefix.vertices = r.varint();
    prefix.flips = r.varint();
    prefix.boundary = r.varint();
    if (!r.ok || r.remaining() < size_t(channels)) return Status::failure("truncated gtri payload");
    const uint64_t pixels = uint64_t(grid_w) * uint64_t(grid_h);
    if (prefix.vertices < 4 || prefix.vertices > pixels)
        return Status::failure("corrupt gtri payload: vertex count out of range");
    if (prefix.boundary < 4 || prefix.boundary > prefix.vertices)
        return Status::failure("corrupt gtri payload: boundary count out of range");
    if (prefix.flips > 64 * prefix.vertices) return Status::failure("corrupt gtri payload: flip count out of range");
    // Every vertex costs at least one coded decision per channel; a single
    // byte cannot carry more than ~730 of the most skewed decisions. This
    // bounds the work a tiny hostile file can ask for.
    const uint64_t stream = r.remaining() - size_t(channels);
    if (prefix.vertices > (stream + 8) * 8 * 1024) return Status::failure("corrupt gtri payload: too many vertices for its size");
    return Status::success();
}

Status read_payload(const uint8_t* data, size_t size, int version, int grid_w, int grid_h, int channels,
                    Payload& p, TriMesh& mesh, Wedges* wedges_out, int threads,
                    const std::function<void()>& second_core_idle) {
    PayloadPrefix prefix;
    Status s = read_payload_prefix(data, size, grid_w, grid_h, channels, prefix);
    if (!s) return s;
    ByteReader r(data, size);
    r.varint();
    r.varint();
    r.varint();
    p.step_index.resize(size_t(channels));
    for (int c = 0; c < channels; ++c) p.step_index[size_t(c)] = uint8_t(r.u8());
    p.snaps.clear();
    if (version >= 6) {
        p.snaps.resize(size_t(channels));
        for (int c = 0; c < channels; ++c) {
            const uint64_t n = r.varint();
            // (Each snap takes at least two bytes.)
            if (!r.ok || n > kMaxSnaps || n > r.remaining() / 2) return Status::failure("corrupt gtri payload: snapped levels");
            Snaps& s = p.snaps[size_t(c)];
            s.resize(size_t(n));
            int64_t q = 0;
            for (size_t k = 0; k < s.size(); ++k) {
                const uint64_t v = r.varint();
                if (k == 0) q = (v & 1) ? -int64_t(v >> 1) - 1 : int64_t(v >> 1);
                else q += int64_t(std::min<uint64_t>(v, uint64_t(1) << 32)) + 1;
                if (!r.ok || q < -kMaxCodedValue || q > kMaxCodedValue)
                    return Status::failure("corrupt gtri payload: snapped levels");
                s[k].q = int32_t(q);
                s[k].offset = int8_t(uint8_t(r.u8()));
            }
            if (!r.ok) return Status::failure("truncated gtri payload");
        }
    }
    p.boundary_vertices = uint32_t(prefix.boundary);
    p.grid_w = grid_w;
    p.grid_h = grid_h;
    RangeDecoder rc(data + r.pos, r.remaining());
    p.position_shift = 0;
    // CGAL's insertion takes about twice as long as the positions' decoding
    // and needs them in order only: on a second thread it follows the
    // decoder (published in batches) instead of waiting for it.
    std::unique_ptr<StreamingDelaunay> streaming;
    PositionSink sink;
    if (threads > 1 && prefix.vertices >= kStreamingVertices) {
        try {
            streaming = std::make_unique<StreamingDelaunay>(size_t(prefix.vertices));
            sink = [&](const Point* points, size_t n) { streaming->publish(points, n); };
        } catch (const std::system_error&) {  // no thread to be had: after the positions, here
        }
    }
    if (!decode_positions(rc, size_t(prefix.vertices), grid_w, grid_h, version >= 3, p.vertices,
                          version >= 7 ? &p.position_shift : nullptr, streaming ? &sink : nullptr))
        return Status::failure("corrupt gtri payload: vertex positions");
    size_t mark = rc.bytes_read();
    auto section_bits = [&]() {
        const size_t now = rc.bytes_read(), bits = 8 * (now - mark);
        mark = now;
        return bits;
    };
    p.read_bits = Payload::ReadBits();
    p.read_bits.positions = 8 * (r.pos + rc.bytes_read());
    // The four corners must be there or the mesh cannot cover the image.
    bool corners[4] = {false, false, false, false};
    for (const Point& v : p.vertices) {
        if (v[0] == 0 && v[1] == 0) corners[0] = true;
        if (v[0] == grid_w - 1 && v[1] == 0) corners[1] = true;
        if (v[0] == 0 && v[1] == grid_h - 1) corners[2] = true;
        if (v[0] == grid_w - 1 && v[1] == grid_h - 1) corners[3] = true;
    }
    if (!(corners[0] && corners[1] && corners[2] && corners[3]))
        return Status::failure("corrupt gtri payload: image corners are not vertices");
    // (Only now, with positions that fit the image: a damaged or hostile
    // size claim fails above before the caller allocates for it.)
    if (!streaming && second_core_idle) second_core_idle();
    if (!(streaming ? streaming->finish(p.vertices, mesh) : delaunay_triangulate(p.vertices, mesh)))
        return Status::failure("corrupt gtri payload: degenerate vertex set");
    if (streaming && second_core_idle) second_core_idle();
    streaming.reset();
    size_t flips = 0;
    if (!decode_flip_rounds(rc, mesh, size_t(prefix.flips), flips, flip_visit_for_version(version)) ||
        flips != prefix.flips)
        return Status::failure("corrupt gtri payload: connectivity");
    p.flip_count = flips;
    p.read_bits.connectivity = section_bits();
    mesh.rotate_to_smallest_vertex();  // renders the same on any CGAL
    if (uint64_t(mesh.boundary_vertex_count()) != prefix.boundary)
        return Status::failure("corrupt gtri payload: boundary count mismatch");
    p.sharp.clear();
    const bool any_sharp = version == 2 || (version >= 3 && rc.decode_direct(1) != 0);
    std::vector<Edge> edges;
    if (any_sharp) {
        edges = interior_edges(mesh);
        if (!decode_sharp_flags(rc, edges, mesh.vertices.size(), p.sharp))
            return Status::failure("corrupt gtri payload: sharp edges");
    }
    p.antialias = false;
    p.offsets.clear();
    if (version >= 9 && any_sharp && rc.decode_direct(1) != 0) {
        p.antialias = true;
        if (!decode_offsets(rc, mesh.vertices, offset_candidates(mesh.vertices, edges, p.sharp, grid_w, grid_h),
                            grid_w, grid_h, p.offsets))
            return Status::failure("corrupt gtri payload: sub-pixel offsets");
        if (std::all_of(p.offsets.begin(), p.offsets.end(), [](const Offset& o) { return o[0] == 0 && o[1] == 0; }))
            p.offsets.clear();
        else if (!fine_mesh_is_positive(fine_mesh(mesh, p.offsets)))
            return Status::failure("corrupt gtri payload: sub-pixel offsets fold the mesh");
    }
    p.read_bits.sharp_edges = section_bits();
    Wedges wedges = build_wedges(mesh, p.sharp);
    const VertexGraph g = earlier_neighbour_graph(wedges);
    p.values.resize(size_t(channels));
    for (int c = 0; c < channels; ++c)
        if (!decode_coefficients(rc, g, size_t(wedges.unknowns), p.values[size_t(c)]))
            return Status::failure("corrupt gtri payload: coefficients");
    p.read_bits.coefficients = section_bits();
    p.line.clear();
    p.line_values.clear();
    if (version >= 5 && rc.decode_direct(1) != 0) {
        if (edges.empty()) edges = interior_edges(mesh);
        if (!decode_line_flags(rc, edges, line_flag_contexts(mesh, p.values[0], step_from_index(p.step_index[0])),
                               mesh.vertices.size(), p.line))
            return Status::failure("corrupt gtri payload: line edges");
        const size_t lines = size_t(std::count_if(p.line.begin(), p.line.end(), [](uint8_t b) { return b != 0; }));
        const VertexGraph lg = line_graph(edges, p.line, mesh.vertices.size());
        p.line_values.resize(size_t(channels));
        for (int c = 0; c < channels; ++c)
            if (!decode_coefficients(rc, lg, lines, p.line_values[size_t(c)]))
                return Status::failure("corrupt gtri payload: line values");
    }
    p.read_bits.lines = section_bits();
    if (rc.overrun()) return Status::failure("truncated gtri payload");
    if (wedges_out) *wedges_out = std::move(wedges);
    return Status::success();
}

// Every channel's dequantised unknowns, for the renderers.
struct ChannelValues {
    std::vector<std::vector<float>> values;  // [channel][unknown]
    std::vector<const float*> planes;        // values[c].data()
};
static ChannelValues dequantised(const Payload& p, const Wedges& wedges) {
    ChannelValues out;
    out.values.assign(p.values.size(), std::vector<float>(size_t(wedges.unknowns)));
    for (size_t c = 0; c < p.values.size(); ++c) {
        for (size_t i = 0; i < out.values[c].size(); ++i) out.values[c][i] = float(payload_value(p, c, p.values[c][i]));
        out.planes.push_back(out.values[c].data());
    }
    return out;
}

void render_payload(const TriMesh& mesh, const Payload& p, const Wedges* known, int threads, float* planes) {
    const size_t gn = size_t(p.grid_w) * size_t(p.grid_h);
    Wedges built;
    if (!known) built = build_wedges(mesh, p.sharp);
    const Wedges& wedges = known ? *known : built;
    // Version 9: the triangles on the moved vertices, then the pixels the
    // sharp edges cross from their rows.
    // (The interior edges, listed once for the sharp edges' pixels and the lines.)
    const std::vector<Edge> edges = p.antialias || !p.line.empty() ? interior_edges(mesh) : std::vector<Edge>();
    TriMesh fine;
    PixelRows rows;
    if (p.antialias) {
        fine = fine_mesh(mesh, p.offsets);
        rows = antialias_rows(fine, wedges.corner, antialiased_pixels(fine, edges, p.sharp, p.grid_w, p.grid_h),
                              p.grid_w, p.grid_h);
    }
    const bool moved = !p.offsets.empty();
    const size_t channels = p.values.size();
    const ChannelValues vals = dequantised(p, wedges);
    std::vector<float*> plane_ptrs;
    for (size_t c = 0; c < channels; ++c) plane_ptrs.push_back(planes + c * gn);
    render_planes(moved ? fine : mesh, wedges.corner, vals.planes, p.grid_w, p.grid_h, plane_ptrs, threads,
                  moved ? kFineScale : 1);
    if (p.antialias)
        for (size_t c = 0; c < channels; ++c) apply_rows(rows, vals.planes[c], planes + c * gn);
    if (!p.line.empty()) {
        std::vector<std::vector<float>> line_values(p.line_values.size());
        for (size_t c = 0; c < p.line_values.size(); ++c)
            for (int32_t q : p.line_values[c]) line_values[c].push_back(float(payload_value(p, c, q)));
        paint_lines(mesh, edges, p.line, line_values, p.grid_w, p.grid_h, planes);
    }
}

// The pixels the line edges paint (render_payload's paint_lines), each
// with the line painted last on it (the one it shows): sorted by pixel.
struct PaintedPixel {
    uint32_t pixel;  // y grid_w + x
    uint32_t edge;   // in interior_edges order
    uint32_t line;   // in flag order (line_values' index)
};
static PixelVector<PaintedPixel> painted_line_pixels(const TriMesh& mesh, const std::vector<Edge>& edges,
                                                     const Payload& p) {
    // (Counted first and held in huge pages from 1 MiB: grown entry by
    // entry, a 4096² file's 140,000 were a quarter of its level's time.)
    size_t count = 0;
    for (size_t i = 0; i < edges.size() && i < p.line.size(); ++i) {
        if (!p.line[i]) continue;
        const Point &a = mesh.vertices[size_t(edges[i][0])], &b = mesh.vertices[size_t(edges[i][1])];
        const int64_t n = std::max(std::abs(int64_t(b[0]) - a[0]), std::abs(int64_t(b[1]) - a[1]));
        count += size_t(std::max<int64_t>(n - 1, 0));  // (for_each_line_pixel's pixels)
    }
    PixelVector<PaintedPixel> painted;  // in paint order
    painted.reserve(count);
    for (size_t i = 0, line = 0; i < edges.size() && i < p.line.size(); ++i) {
        if (!p.line[i]) continue;
        for_each_line_pixel(mesh.vertices[size_t(edges[i][0])], mesh.vertices[size_t(edges[i][1])], [&](int x, int y) {
            painted.push_back({uint32_t(y) * uint32_t(p.grid_w) + uint32_t(x), uint32_t(i), uint32_t(line)});
        });
        ++line;
    }
    // By pixel, then in paint order (line), and the last of each pixel
    // kept, in place (no copy or sort buffer of every painted pixel: fresh
    // pages fault slowly).
    std::sort(painted.begin(), painted.end(), [](const PaintedPixel& a, const PaintedPixel& b) {
        return a.pixel != b.pixel ? a.pixel < b.pixel : a.line < b.line;
    });
    size_t shown = 0;
    for (size_t k = 0; k < painted.size(); ++k)
        if (k + 1 == painted.size() || painted[k + 1].pixel != painted[k].pixel) painted[shown++] = painted[k];
    painted.resize(shown);
    return painted;
}

// The spline at the centre of each painted pixel (in their order; pixel k's
// channel c at [k C + c]), as apply_rows gives it from centre_rows' rows,
// found beside its line edge: a line's pixel centre lies in one of its
// edge's two triangles or at one of their corners, else (near the edge's
// ends) in a triangle around one of its end vertices; the rare rest by
// centre_rows' sweep of every triangle (which alone took 45 ms of a 4096²
// file's level, and its rows, stored, more in page faults).
static std::vector<float> painted_centre_values(const TriMesh& fine, const std::vector<std::array<int32_t, 3>>& corner,
                                                const std::vector<Edge>& edges,
                                                const PixelVector<PaintedPixel>& painted,
                                                const std::vector<std::vector<float>>& vals, int w, int h) {
    const size_t C = vals.size();
    std::vector<float> out(painted.size() * C);
    // Each vertex's triangles (CSR), each line edge's two triangles, and the
    // triangles tried, ready for point tests, once each.
    std::vector<uint32_t> fan_start;
    std::vector<int32_t> fan;
    fine.vertex_triangles(fan_start, fan);
    std::vector<std::array<int32_t, 2>> beside(edges.size(), {-2, -2});
    std::vector<int32_t> prepared(fine.tris.size(), -1);
    std::vector<FineTriangle> triangles;
    // The row of one pixel: its unknowns and weights as centre_rows lists
    // them (a corner's pixel: that vertex's primary unknown; a repeated
    // unknown merged), then its values.
    int32_t unknown[3];
    double weight[3];
    int n = 0;
    auto add = [&](int32_t u, double wgt) {
        for (int j = 0; j < n; ++j)
            if (unknown[j] == u) {
                weight[j] += wgt;
                return;
            }
        unknown[n] = u;
        weight[n++] = wgt;
    };
    auto try_triangle = [&](int32_t t, int64_t px, int64_t py) {
        if (t < 0) return false;
        const auto& T = fine.tris[size_t(t)];
        for (int c = 0; c < 3; ++c) {
            const Point& v = fine.vertices[size_t(T[size_t(c)])];
            if (v[0] == px && v[1] == py) {
                n = 0;
                add(T[size_t(c)], 1.0);
                return true;
            }
        }
        if (prepared[size_t(t)] < 0) {
            prepared[size_t(t)] = int32_t(triangles.size());
            triangles.emplace_back(fine, size_t(t));
        }
        const FineTriangle& tt = triangles[size_t(prepared[size_t(t)])];
        if (!tt.inside(px, py)) return false;
        const double inv = 1.0 / (double(tt.area2) * 1.0);  // (as centre_rows weighs its one sample)
        const double b0 = double(tt.edge(0, px, py)) * inv, b1 = double(tt.edge(1, px, py)) * inv;
        const auto& Cn = corner[size_t(t)];
        n = 0;
        add(Cn[0], b0);
        add(Cn[1], b1);
        add(Cn[2], 1.0 - b0 - b1);
        return true;
    };
    std::vector<uint32_t> rest, rest_slot;  // pixels left to the sweep, and their places
    for (size_t k = 0; k < painted.size(); ++k) {
        const uint32_t ei = painted[k].edge;
        const Edge& e = edges[ei];
        if (beside[ei][0] == -2) {
            int t0 = -1, i0 = 0;
            beside[ei] = fine.find_edge(e[0], e[1], t0, i0) ? std::array<int32_t, 2>{t0, fine.nbr[size_t(t0)][size_t(i0)]}
                                                             : std::array<int32_t, 2>{-1, -1};
        }
        const int64_t px = int64_t(painted[k].pixel % uint32_t(w)) * kFineScale;
        const int64_t py = int64_t(painted[k].pixel / uint32_t(w)) * kFineScale;
        bool found = try_triangle(beside[ei][0], px, py) || try_triangle(beside[ei][1], px, py);
        for (int32_t v : {e[0], e[1]})
            for (uint32_t f = fan_start[size_t(v)]; f < fan_start[size_t(v) + 1] && !found; ++f)
                found = try_triangle(fan[f], px, py);
        if (!found) {
            rest.push_back(painted[k].pixel);
            rest_slot.push_back(uint32_t(k));
            continue;
        }
        for (size_t c = 0; c < C; ++c) {
            double v = 0;
            for (int j = 0; j < n; ++j) v += weight[j] * double(vals[c][size_t(unknown[j])]);
            out[k * C + c] = float(v);
        }
    }
    if (!rest.empty()) {
        const PixelRows swept = centre_rows(fine, corner, rest, w, h);
        for (size_t r = 0; r < rest.size(); ++r)
            for (size_t c = 0; c < C; ++c) {
                double v = 0;
                for (uint32_t j = swept.start[r]; j < swept.start[r + 1]; ++j)
                    v += swept.weight[j] * double(vals[c][size_t(swept.unknown[j])]);
                out[size_t(rest_slot[r]) * C + c] = float(v);
            }
    }
    return out;
}

// The spline at point (x, y) (pixels) near edge (a, b): in whichever of the
// edge's triangles holds it best (the largest least barycentric weight),
// its weights clamped to that triangle.
static void spline_near_edge(const TriMesh& m, int scale, const std::vector<std::array<int32_t, 3>>& corner,
                             const std::vector<std::vector<float>>& vals, const Edge& e, double x, double y,
                             std::vector<float>& out) {
    int t0 = -1, i0 = 0;
    if (!m.find_edge(e[0], e[1], t0, i0)) return;
    const int cand[2] = {t0, m.nbr[size_t(t0)][size_t(i0)]};
    int best = -1;
    double best_min = -1e300, best_w[3] = {1, 0, 0};
    for (int t : cand) {
        if (t < 0) continue;
        const auto& T = m.tris[size_t(t)];
        double px[3], py[3];
        for (int k = 0; k < 3; ++k) {
            px[k] = double(m.vertices[size_t(T[size_t(k)])][0]) / scale;
            py[k] = double(m.vertices[size_t(T[size_t(k)])][1]) / scale;
        }
        const double d = (px[1] - px[0]) * (py[2] - py[0]) - (px[2] - px[0]) * (py[1] - py[0]);
        if (d == 0) continue;
        double w[3];
        w[1] = ((x - px[0]) * (py[2] - py[0]) - (px[2] - px[0]) * (y - py[0])) / d;
        w[2] = ((px[1] - px[0]) * (y - py[0]) - (x - px[0]) * (py[1] - py[0])) / d;
        w[0] = 1.0 - w[1] - w[2];
        const double least = std::min({w[0], w[1], w[2]});
        if (least > best_min) {
            best_min = least;
            best = t;
            double sum = 0;
            for (int k = 0; k < 3; ++k) sum += (best_w[k] = std::max(0.0, w[k]));
            for (double& v : best_w) v /= sum;
        }
    }
    if (best < 0) return;
    for (size_t c = 0; c < vals.size(); ++c) {
        double v = 0;
        for (int k = 0; k < 3; ++k) v += best_w[k] * double(vals[c][size_t(corner[size_t(best)][size_t(k)])]);
        out[c] = float(v);
    }
}

void render_payload_area(const TriMesh& mesh, const Payload& p, const Wedges* known, int out_w, int out_h,
                         int threads, float* planes) {
    Wedges built;
    if (!known) built = build_wedges(mesh, p.sharp);
    const Wedges& wedges = known ? *known : built;
    const ChannelValues cv = dequantised(p, wedges);
    const std::vector<std::vector<float>>& vals = cv.values;
    const bool moved = !p.offsets.empty();
    TriMesh fine;
    if (moved) fine = fine_mesh(mesh, p.offsets);
    const TriMesh& m = moved ? fine : mesh;
    const int scale = moved ? kFineScale : 1;
    AreaAccumulator acc({p.grid_w, p.grid_h, out_w, out_h, scale}, int(p.values.size()), planes);
    acc.add_mesh(m, wedges.corner, cv.planes, threads);
    if (!p.line.empty()) {
        // Each line pixel's square raised from the spline to the line's
        // value; where lines share a pixel, the later one's (as painted).
        const std::vector<Edge> edges = interior_edges(mesh);
        std::vector<float> under(p.values.size()), delta(p.values.size());
        for (const PaintedPixel& px : painted_line_pixels(mesh, edges, p)) {
            const int x = int(px.pixel % uint32_t(p.grid_w)), y = int(px.pixel / uint32_t(p.grid_w));
            std::fill(under.begin(), under.end(), 0.0f);
            spline_near_edge(m, scale, wedges.corner, vals, edges[px.edge], x, y, under);
            for (size_t c = 0; c < p.values.size(); ++c)
                delta[c] = float(payload_value(p, c, p.line_values[c][px.line])) - under[c];
            acc.add_pixel_square(x, y, delta.data());
        }
    }
    acc.finish();
}

void render_payload_box(const TriMesh& mesh, const Payload& p, const Wedges* known, int shown_w, int shown_h,
                        int out_w, int out_h, int threads, float* planes) {
    Wedges built;
    if (!known) built = build_wedges(mesh, p.sharp);
    const Wedges& wedges = known ? *known : built;
    const size_t C = p.values.size();
    const ChannelValues cv = dequantised(p, wedges);
    const std::vector<std::vector<float>>& vals = cv.values;
    const bool moved = !p.offsets.empty();
    const TriMesh fine = (moved || p.antialias || !p.line.empty()) ? fine_mesh(mesh, p.offsets) : TriMesh();
    BoxAccumulator acc(shown_w, shown_h, p.grid_w, out_w, out_h, int(C), planes);
    acc.add_mesh(moved ? fine : mesh, wedges.corner, cv.planes, moved ? kFineScale : 1, threads);
    // Pixels render_payload sets otherwise than the spline at their centre:
    // each raised from that to what it shows. (A row's value as apply_rows
    // computes it.)
    auto row_value = [&](const PixelRows& rows, size_t k, size_t c) {
        double v = 0;
        for (uint32_t e = rows.start[k]; e < rows.start[k + 1]; ++e) v += rows.weight[e] * double(vals[c][size_t(rows.unknown[e])]);
        return float(v);
    };
    std::vector<float> delta(C);
    const std::vector<Edge> edges = p.antialias || !p.line.empty() ? interior_edges(mesh) : std::vector<Edge>();
    PixelRows aa, aa_centres;
    if (p.antialias) {
        aa = antialias_rows(fine, wedges.corner, antialiased_pixels(fine, edges, p.sharp, p.grid_w, p.grid_h),
                            p.grid_w, p.grid_h, &aa_centres);
        for (size_t k = 0; k < aa.pixel.size(); ++k) {
            for (size_t c = 0; c < C; ++c) delta[c] = row_value(aa, k, c) - row_value(aa_centres, k, c);
            acc.add_pixel(int(aa.pixel[k] % uint32_t(p.grid_w)), int(aa.pixel[k] / uint32_t(p.grid_w)), delta.data());
        }
    }
    if (!p.line.empty()) {
        // The last line painted on a pixel is what it shows.
        const PixelVector<PaintedPixel> painted = painted_line_pixels(mesh, edges, p);
        const std::vector<float> centre = painted_centre_values(fine, wedges.corner, edges, painted, vals, p.grid_w,
                                                                p.grid_h);
        for (size_t k = 0; k < painted.size(); ++k) {
            // What the pixel showed before the line: its anti-aliased value or its centre's.
            const uint32_t pixel = painted[k].pixel;
            const auto at = std::lower_bound(aa.pixel.begin(), aa.pixel.end(), pixel);
            const bool is_aa = at != aa.pixel.end() && *at == pixel;
            for (size_t c = 0; c < C; ++c) {
                const float under = is_aa ? row_value(aa, size_t(at - aa.pixel.begin()), c) : centre[k * C + c];
                delta[c] = float(payload_value(p, c, p.line_values[c][painted[k].line])) - under;
            }
            acc.add_pixel(int(pixel % uint32_t(p.grid_w)), int(pixel / uint32_t(p.grid_w)), delta.data());
        }
    }
    acc.finish();
}

std::vector<float> render_payload(const TriMesh& mesh, const Payload& p, const Wedges* known, int threads) {
    std::vector<float> planes(size_t(p.grid_w) * size_t(p.grid_h) * p.values.size());
    render_payload(mesh, p, known, threads, planes.data());
    return planes;
}

}  // namespace gtri
