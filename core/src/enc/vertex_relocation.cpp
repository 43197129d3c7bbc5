#include "enc/vertex_relocation.h"

#include <algorithm>
#include <array>
#include <cstdint>

#include "common/planes.h"
#include "enc/plane_moments.h"
#include "common/position_grid.h"
#include "common/raster.h"


namespace gtri {

namespace {
// Mean squared error per pixel and channel (unit range) below which a star
// counts as exact: PSNR 90 dB, as the encoder's exact fits.
constexpr double kNegligibleMse = 1e-9;

// Over triangle T = (v, b, c), all edges inclusive (as linear_triangle_sse):
// per channel, adds the squared residual r = f - s to sse and <phi, r> to
// pr, where phi is v's hat function; returns <phi, phi>. Along a row s and
// phi are affine, so a row costs closed forms in the row's moments.
// `U`: the unknowns at T's corners (in T's order), which index `values`.
double triangle_moments(const TriMesh& m, const std::array<int32_t, 3>& T, const std::array<int32_t, 3>& U,
                        const PlaneMoments& moments, const std::vector<std::vector<double>>& values,
                        std::vector<double>& sse, double* pr) {
    const Point& A = m.vertices[size_t(T[0])];
    const Point& B = m.vertices[size_t(T[1])];
    const Point& C = m.vertices[size_t(T[2])];
    const int64_t area2 = orient(A, B, C);
    if (area2 <= 0) return 0.0;
    const double inv = 1.0 / double(area2);
    const detail::EdgeFunction E[3] = {detail::edge_function(B, C), detail::edge_function(C, A),
                                       detail::edge_function(A, B)};
    const bool inclusive[3] = {true, true, true};
    const size_t channels = moments.channels();
    detail::AffineInterpolant g[kMaxPlaneChannels];
    for (size_t ch = 0; ch < channels; ++ch) {
        const auto& val = values[ch];
        g[ch] = detail::affine_interpolant(E, val[size_t(U[0])], val[size_t(U[1])], val[size_t(U[2])], inv);
    }
    double pp = 0;
    const double dphi = double(E[0].a) * inv;
    triangle_spans(A, B, C, inclusive, [&](int y, int lo, int hi) {
        const double n = double(hi - lo + 1), K1 = run_k1(n), K2 = run_k2(n);
        // phi = p0 + dphi k and s = s0 + gx k at pixel lo + k.
        const double p0 = (double(E[0].a) * lo + double(E[0].b) * y + double(E[0].c)) * inv;
        pp += p0 * p0 * n + 2.0 * p0 * dphi * K1 + dphi * dphi * K2;
        for (size_t ch = 0; ch < channels; ++ch) {
            const PlaneMoments::Run r = moments.run(ch, y, lo, hi - lo + 1);
            const double gx = g[ch].gx, s0 = g[ch].g0 + g[ch].gy * y + gx * lo;
            sse[ch] += run_affine_sse(r, n, s0, gx);
            // sum phi (f - s) = p0 (F - s0 n - gx K1) + dphi (KF - s0 K1 - gx K2)
            pr[ch] += p0 * (r.f - s0 * n - gx * K1) + dphi * (r.kf - s0 * K1 - gx * K2);
        }
    });
    return pp;
}
}  // namespace

size_t relocate_vertices(TriMesh& mesh, const PlaneMoments& moments, std::vector<std::vector<double>>& values,
                         int passes, int steps, double min_gain, int shift, const Wedges* wedges) {
    const int w = moments.width(), h = moments.height();
    const PositionGrid grid(w, h, shift);
    const int stride = grid.step();
    const size_t nv = mesh.vertices.size();
    // The unknown at each corner: the vertex itself without sharp edges.
    const std::vector<std::array<int32_t, 3>>& corner = wedges ? wedges->corner : mesh.tris;
    if (corner.size() != mesh.tris.size()) return 0;
    // Each vertex's star: the triangles around it (CSR), fixed while only
    // positions change.
    std::vector<uint32_t> first(nv + 1, 0);
    for (const auto& T : mesh.tris)
        for (int32_t v : T) ++first[size_t(v) + 1];
    for (size_t v = 0; v < nv; ++v) first[v + 1] += first[v];
    std::vector<int32_t> star(first[nv]);
    {
        std::vector<uint32_t> fill(first.begin(), first.end() - 1);
        for (size_t t = 0; t < mesh.tris.size(); ++t)
            for (int32_t v : mesh.tris[t]) star[fill[size_t(v)]++] = int32_t(t);
    }
    std::vector<uint8_t> occupied(size_t(w) * size_t(h), 0);
    for (const Point& p : mesh.vertices) occupied[size_t(p[1]) * size_t(w) + size_t(p[0])] = 1;
    const std::vector<uint8_t> border = mesh.border_vertices();

    // The star's squared error with v's values at their best for its
    // position: the error is quadratic in each value, so one pass gives the
    // sums that say where its minimum is (best_values, per channel).
    // With sharp edges v has one unknown per wedge of its star ("slots"):
    // each gets its own best value.
    const size_t channels = moments.channels();
    std::vector<double> sse(channels);
    std::vector<int32_t> slot_unknown;          // per slot, v's unknown
    std::vector<double> pp, pr, best_values;    // per slot; pr and best_values [slot * channels + c]
    auto star_error = [&](size_t v) {
        std::fill(sse.begin(), sse.end(), 0.0);
        slot_unknown.clear();
        pp.clear();
        pr.clear();
        for (uint32_t k = first[v]; k < first[v + 1]; ++k) {
            const size_t t = size_t(star[k]);
            auto T = mesh.tris[t];
            auto U = corner[t];
            while (T[0] != int32_t(v)) {
                std::rotate(T.begin(), T.begin() + 1, T.end());
                std::rotate(U.begin(), U.begin() + 1, U.end());
            }
            size_t s = 0;
            while (s < slot_unknown.size() && slot_unknown[s] != U[0]) ++s;
            if (s == slot_unknown.size()) {
                slot_unknown.push_back(U[0]);
                pp.push_back(0.0);
                pr.resize(pr.size() + channels, 0.0);
            }
            pp[s] += triangle_moments(mesh, T, U, moments, values, sse, &pr[s * channels]);
        }
        best_values.resize(pr.size());
        double total = 0;
        for (size_t c = 0; c < channels; ++c) {
            double e = sse[c];
            for (size_t s = 0; s < slot_unknown.size(); ++s) {
                const double p = pr[s * channels + c];
                const double shift = pp[s] > 0 ? p / pp[s] : 0.0;
                best_values[s * channels + c] = values[c][size_t(slot_unknown[s])] + shift;
                e -= shift * p;
            }
            total += e;
        }
        return total;
    };
    auto star_area = [&](size_t v) {
        int64_t area2 = 0;
        for (uint32_t k = first[v]; k < first[v + 1]; ++k) {
            const auto& T = mesh.tris[size_t(star[k])];
            area2 += orient(mesh.vertices[size_t(T[0])], mesh.vertices[size_t(T[1])], mesh.vertices[size_t(T[2])]);
        }
        return 0.5 * double(area2);
    };
    // The star stays a fan around v: every triangle keeps a positive area.
    auto star_valid = [&](size_t v) {
        for (uint32_t k = first[v]; k < first[v + 1]; ++k) {
            const auto& T = mesh.tris[size_t(star[k])];
            if (orient(mesh.vertices[size_t(T[0])], mesh.vertices[size_t(T[1])], mesh.vertices[size_t(T[2])]) <= 0)
                return false;
        }
        return true;
    };
    static const int kOffsets[8][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {-1, -1}, {1, -1}, {-1, 1}};
    // A later pass looks again only at vertices whose star moved since
    // their last look (itself or a neighbour): the others would stay.
    uint64_t clock = 0;
    std::vector<uint64_t> last_move(nv, 0), last_look(nv, 0);
    auto star_moved_since_look = [&](size_t v) {
        for (uint32_t k = first[v]; k < first[v + 1]; ++k)
            for (int32_t u : mesh.tris[size_t(star[k])])
                if (last_move[size_t(u)] > last_look[v]) return true;
        return false;
    };
    size_t moves = 0;
    for (int pass = 0; pass < passes; ++pass) {
        size_t made = 0;
        for (size_t v = 0; v < nv; ++v) {
            if (border[v] || (pass > 0 && !star_moved_since_look(v))) continue;
            last_look[v] = ++clock;
            double current = star_error(v);
            // A star that fits to rounding (an exact region) stays: relative
            // gains there are noise, and a move would only unsettle it.
            if (current <= kNegligibleMse * double(channels) * star_area(v)) continue;
            for (int step = 0; step < steps; ++step) {
                const Point home = mesh.vertices[v];
                Point best = home;
                double best_sse = current;
                std::vector<double> moved_values;
                std::vector<int32_t> moved_unknowns;
                for (const auto& d : kOffsets) {
                    Point p{home[0] + stride * d[0], home[1] + stride * d[1]};
                    if (stride > 1) {
                        // (Onto the lattice: the last column and row are on it too.)
                        const int32_t q = grid.nearest(std::clamp(p[1], 0, h - 1) * w + std::clamp(p[0], 0, w - 1));
                        p = {q % w, q / w};
                        if (p == home) continue;
                    }
                    if (p[0] < 0 || p[1] < 0 || p[0] >= w || p[1] >= h) continue;
                    if (occupied[size_t(p[1]) * size_t(w) + size_t(p[0])]) continue;
                    mesh.vertices[v] = p;
                    if (star_valid(v)) {
                        const double s = star_error(v);
                        if (s < best_sse) {
                            best_sse = s;
                            best = p;
                            moved_values = best_values;
                            moved_unknowns = slot_unknown;
                        }
                    }
                    mesh.vertices[v] = home;
                }
                if (best == home || best_sse > current * (1.0 - min_gain)) break;
                occupied[size_t(home[1]) * size_t(w) + size_t(home[0])] = 0;
                occupied[size_t(best[1]) * size_t(w) + size_t(best[0])] = 1;
                mesh.vertices[v] = best;
                for (size_t k = 0; k < moved_unknowns.size(); ++k)
                    for (size_t c = 0; c < channels; ++c)
                        values[c][size_t(moved_unknowns[k])] = moved_values[k * channels + c];
                current = best_sse;  // (star_error at the new home, its values set)
                last_move[v] = ++clock;
                ++made;
            }
        }
        moves += made;
        if (made == 0) break;
    }
    return moves;
}

}  // namespace gtri
