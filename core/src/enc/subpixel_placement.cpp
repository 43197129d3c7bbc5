#include "enc/subpixel_placement.h"

#include <algorithm>

#include "common/planes.h"
#include "common/raster.h"
#include "format/subpixel_coder.h"

namespace gtri {

namespace {

// The bits an offset is taken to cost: its flag and two bits an axis,
// against a flag that mostly says "stays".
constexpr double kMovedBitsPerAxis = 2.0, kMovedFlagBits = 2.0, kStayFlagBits = 0.3;
constexpr int kPasses = 1;

struct Local {
    std::vector<int32_t> star;   // triangles at v
    std::vector<int32_t> ring;   // every triangle at a vertex of the star (star included)
    std::vector<Edge> sharp;     // sharp edges of the ring's triangles
    std::vector<uint32_t> pixels;  // pixels a move of v can change, sorted
    std::vector<FineTriangle> tests;  // the ring's, at v's position now
    std::vector<int32_t> vertices;    // the ring's
};

class Placement {
public:
    Placement(const TriMesh& mesh, const Wedges& wedges, const std::vector<Edge>& edges,
              const std::vector<uint8_t>& sharp, const std::vector<std::vector<double>>& coefficients,
              const std::vector<const float*>& planes, int gw, int gh, const OffsetPrice& price)
        : mesh_(mesh), wedges_(wedges), coefficients_(coefficients), planes_(planes), gw_(gw), gh_(gh),
          price_(price), fine_(fine_mesh(mesh, {})) {
        for (size_t i = 0; i < edges.size(); ++i)
            if (sharp[i]) sharp_.push_back(edges[i]);
        std::sort(sharp_.begin(), sharp_.end());
        mesh.vertex_triangles(at_start_, at_);  // the triangles at each vertex
        candidates_ = offset_candidates(mesh.vertices, edges, sharp, gw, gh);
        offsets_.assign(mesh.vertices.size(), Offset{0, 0});
    }

    std::vector<Offset> run() {
        for (int pass = 0; pass < kPasses; ++pass) {
            bool changed = false;
            for (size_t v = 0; v < mesh_.vertices.size(); ++v)
                if (candidates_[v]) changed |= place(int32_t(v));
            if (!changed) break;
        }
        return offsets_;
    }

private:
    bool is_sharp(int32_t a, int32_t b) const {
        const Edge e{std::min(a, b), std::max(a, b)};
        return std::binary_search(sharp_.begin(), sharp_.end(), e);
    }

    void set_offset(int32_t v, Offset o) {
        offsets_[size_t(v)] = o;
        const Point& p = mesh_.vertices[size_t(v)];
        fine_.vertices[size_t(v)] = {p[0] * kFineScale + kOffsetUnit * o[0], p[1] * kFineScale + kOffsetUnit * o[1]};
    }

    bool star_positive(const Local& l) const {
        for (int32_t t : l.star) {
            const auto& T = fine_.tris[size_t(t)];
            if (orient(fine_.vertices[size_t(T[0])], fine_.vertices[size_t(T[1])], fine_.vertices[size_t(T[2])]) <= 0)
                return false;
        }
        return true;
    }

    // The pixels a sharp edge of v's star crosses, at v's position now, and
    // their neighbours: where a move shifts the anti-aliased side. (Inside
    // the star a move changes the interpolation too, but a drawing is flat
    // there; the trial measures everything.)
    void add_star_pixels(const Local& l, int32_t v, std::vector<uint32_t>& out) const {
        for (const Edge& e : l.sharp) {
            if (e[0] != v && e[1] != v) continue;
            const Point& p = fine_.vertices[size_t(e[0])];
            const Point& q = fine_.vertices[size_t(e[1])];
            const std::vector<uint32_t> crossed = antialiased_pixels_of_segment(p, q, gw_, gh_);
            for (uint32_t pix : crossed) {
                const int64_t y = pix / uint32_t(gw_), x = pix - y * gw_;
                for (int64_t dy = -1; dy <= 1; ++dy)
                    for (int64_t dx = -1; dx <= 1; ++dx)
                        if (x + dx >= 0 && x + dx < gw_ && y + dy >= 0 && y + dy < gh_)
                            out.push_back(uint32_t((y + dy) * gw_ + x + dx));
            }
        }
    }

    std::vector<Offset> options(int32_t v) const {
        std::vector<Offset> o;
        const Point& p = mesh_.vertices[size_t(v)];
        const bool fx = offset_axis_free(p, 0, gw_, gh_), fy = offset_axis_free(p, 1, gw_, gh_);
        for (int oy = fy ? kOffsetMin : 0; oy <= (fy ? kOffsetMax : 0); ++oy)
            for (int ox = fx ? kOffsetMin : 0; ox <= (fx ? kOffsetMax : 0); ++ox) o.push_back({int8_t(ox), int8_t(oy)});
        return o;
    }

    double bits(int32_t v, const Offset& o) const {
        if (o[0] == 0 && o[1] == 0) return kStayFlagBits;
        const Point& p = mesh_.vertices[size_t(v)];
        return kMovedFlagBits + kMovedBitsPerAxis * (int(offset_axis_free(p, 0, gw_, gh_)) +
                                                     int(offset_axis_free(p, 1, gw_, gh_)));
    }

    Local local(int32_t v) const {
        Local l;
        l.star.assign(at_.begin() + at_start_[size_t(v)], at_.begin() + at_start_[size_t(v) + 1]);
        for (int32_t t : l.star)
            for (int32_t u : mesh_.tris[size_t(t)])
                l.ring.insert(l.ring.end(), at_.begin() + at_start_[size_t(u)], at_.begin() + at_start_[size_t(u) + 1]);
        std::sort(l.ring.begin(), l.ring.end());
        l.ring.erase(std::unique(l.ring.begin(), l.ring.end()), l.ring.end());
        for (int32_t t : l.ring) l.vertices.insert(l.vertices.end(), mesh_.tris[size_t(t)].begin(), mesh_.tris[size_t(t)].end());
        std::sort(l.vertices.begin(), l.vertices.end());
        l.vertices.erase(std::unique(l.vertices.begin(), l.vertices.end()), l.vertices.end());
        // The star first: most sub-samples near v lie in it.
        std::stable_partition(l.ring.begin(), l.ring.end(), [&](int32_t t) {
            return std::find(l.star.begin(), l.star.end(), t) != l.star.end();
        });
        for (int32_t t : l.ring) {
            const auto& T = mesh_.tris[size_t(t)];
            for (int k = 0; k < 3; ++k) {
                const int32_t a = T[size_t(k)], b = T[size_t((k + 1) % 3)];
                if (is_sharp(a, b)) l.sharp.push_back({std::min(a, b), std::max(a, b)});
            }
        }
        std::sort(l.sharp.begin(), l.sharp.end());
        l.sharp.erase(std::unique(l.sharp.begin(), l.sharp.end()), l.sharp.end());
        return l;
    }

    // The spline at fine point (x, y) on the ring, channel by channel, into
    // `out`; false where no ring triangle holds it.
    bool sample(const Local& l, int64_t x, int64_t y, double* out) const {
        for (size_t i = 0; i < l.ring.size(); ++i) {
            const int32_t t = l.ring[i];
            double b0, b1;
            if (!l.tests[i].holds(x, y, b0, b1)) continue;
            const auto& C = wedges_.corner[size_t(t)];
            for (size_t c = 0; c < planes_.size(); ++c) {
                const auto& a = coefficients_[c];
                out[c] = b0 * a[size_t(C[0])] + b1 * a[size_t(C[1])] + (1.0 - b0 - b1) * a[size_t(C[2])];
            }
            return true;
        }
        return false;
    }

    // The weighted squared error of l's pixels as drawn now: the star's
    // triangles rastered (most of the pixels, at the cost of a render), the
    // band its move uncovers located on the rest of the ring, and the pixels
    // the local sharp edges cross from their sub-samples.
    double error(Local& l) const {
        l.tests.clear();
        for (int32_t t : l.ring) l.tests.emplace_back(fine_, size_t(t));
        const size_t nc = planes_.size();
        const size_t n = l.pixels.size();
        double sse = 0;
        double v[kMaxPlaneChannels], acc[kMaxPlaneChannels];
        for (size_t k = 0; k < n; ++k) {
            const uint32_t pix = l.pixels[k];
            const int64_t y = pix / uint32_t(gw_), x = pix - y * gw_;
            bool aa = false;
            const int64_t fx = x * kFineScale, fy = y * kFineScale, half = kFineScale / 2;
            for (const Edge& e : l.sharp) {
                const Point& p = fine_.vertices[size_t(e[0])];
                const Point& q = fine_.vertices[size_t(e[1])];
                if (std::max(p[0], q[0]) < fx - half || std::min(p[0], q[0]) > fx + half ||
                    std::max(p[1], q[1]) < fy - half || std::min(p[1], q[1]) > fy + half)
                    continue;
                if (segment_meets_pixel(p, q, x, y)) {
                    aa = true;
                    break;
                }
            }
            int count = 0;
            if (aa) {
                std::fill(acc, acc + nc, 0.0);
                for (int s = 0; s < kSubsamples * kSubsamples; ++s)
                    if (sample(l, x * kFineScale + subsample_dx(s), y * kFineScale + subsample_dy(s), v)) {
                        for (size_t c = 0; c < nc; ++c) acc[c] += v[c];
                        ++count;
                    }
                for (size_t c = 0; c < nc; ++c) acc[c] /= std::max(1, count);
            } else {
                // A centre on a vertex of the ring takes its primary value.
                int32_t at_vertex = -1;
                for (int32_t u : l.vertices)
                    if (fine_.vertices[size_t(u)][0] == fx && fine_.vertices[size_t(u)][1] == fy) at_vertex = u;
                if (at_vertex >= 0) {
                    for (size_t c = 0; c < nc; ++c) acc[c] = coefficients_[c][size_t(at_vertex)];
                    count = 1;
                } else if (sample(l, fx, fy, acc)) {
                    count = 1;
                }
            }
            if (count == 0) continue;
            for (size_t c = 0; c < nc; ++c) {
                const double d = acc[c] - double(planes_[c][pix]);
                sse += price_.weight[c] * d * d;
            }
        }
        return sse;
    }

    // v to its best offset; true if it moved.
    bool place(int32_t v) {
        Local l = local(v);
        if (l.sharp.empty()) return false;
        const Offset start = offsets_[size_t(v)];
        const std::vector<Offset> opts = options(v);
        std::vector<uint32_t> all;
        for (const Offset& o : opts) {
            set_offset(v, o);
            if (star_positive(l)) add_star_pixels(l, v, all);
        }
        if (mask_.empty()) mask_.assign(size_t(gw_) * size_t(gh_), 0);
        for (uint32_t p : all)
            if (!mask_[p]) {
                mask_[p] = 1;
                l.pixels.push_back(p);
            }
        for (uint32_t p : l.pixels) mask_[p] = 0;
        std::sort(l.pixels.begin(), l.pixels.end());
        set_offset(v, start);
        double best_cost = error(l) + price_.bit_price * bits(v, start);
        Offset best = start;
        for (const Offset& o : opts) {
            if (o == start) continue;
            set_offset(v, o);
            if (!star_positive(l)) continue;
            const double cost = error(l) + price_.bit_price * bits(v, o);
            if (cost < best_cost) {
                best_cost = cost;
                best = o;
            }
        }
        set_offset(v, best);
        return best != start;
    }

    const TriMesh& mesh_;
    const Wedges& wedges_;
    const std::vector<std::vector<double>>& coefficients_;
    const std::vector<const float*>& planes_;
    const int gw_, gh_;
    const OffsetPrice& price_;
    TriMesh fine_;
    std::vector<Edge> sharp_;
    std::vector<uint32_t> at_start_;
    std::vector<int32_t> at_;
    std::vector<uint8_t> candidates_;
    std::vector<Offset> offsets_;
    std::vector<uint8_t> mask_;  // place()'s scratch: per pixel of the image
};

}  // namespace

std::vector<Offset> choose_offsets(const TriMesh& mesh, const Wedges& wedges, const std::vector<Edge>& edges,
                                   const std::vector<uint8_t>& sharp,
                                   const std::vector<std::vector<double>>& coefficients,
                                   const std::vector<const float*>& planes, int gw, int gh, const OffsetPrice& price) {
    return Placement(mesh, wedges, edges, sharp, coefficients, planes, gw, gh, price).run();
}

}  // namespace gtri
