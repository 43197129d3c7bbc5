#include "enc/structure.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace gtri {

namespace {
// More segments than this at one image are texture's, not a drawing's; the
// crossing test is quadratic in them.
constexpr size_t kMaxSegments = 4096;

struct EdgePixel {
    float x, y;    // the localised edge point, in pixels
    int8_t dx, dy; // the gradient's direction, on the 8-neighbourhood
    bool merged;   // the middle of a thin line (merge_thin_lines)
};

struct SubPoint {
    double x, y;
};

// The colour gradient's strength (the root of the largest eigenvalue of its
// tensor, summed over the planes) and direction, by central differences.
void gradient_field(const std::vector<const float*>& planes, int w, int h, std::vector<float>& mag,
                    std::vector<float>& nx, std::vector<float>& ny) {
    const size_t n = size_t(w) * size_t(h);
    mag.assign(n, 0.0f);
    nx.assign(n, 0.0f);
    ny.assign(n, 0.0f);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            double jxx = 0, jxy = 0, jyy = 0;
            const size_t xl = size_t(std::max(x - 1, 0)), xr = size_t(std::min(x + 1, w - 1));
            const size_t yu = size_t(std::max(y - 1, 0)), yd = size_t(std::min(y + 1, h - 1));
            for (const float* P : planes) {
                const double gx = 0.5 * (P[size_t(y) * w + xr] - P[size_t(y) * w + xl]);
                const double gy = 0.5 * (P[yd * w + x] - P[yu * w + x]);
                jxx += gx * gx;
                jxy += gx * gy;
                jyy += gy * gy;
            }
            const double half = 0.5 * (jxx - jyy);
            const double l1 = 0.5 * (jxx + jyy) + std::sqrt(half * half + jxy * jxy);
            if (l1 <= 0) continue;
            // The eigenvector of l1: of its two forms the better conditioned.
            double ex = jxy, ey = l1 - jxx;
            if (std::abs(l1 - jyy) + std::abs(jxy) > std::abs(ex) + std::abs(ey)) ex = l1 - jyy, ey = jxy;
            const double len = std::hypot(ex, ey);
            const size_t p = size_t(y) * w + x;
            mag[p] = float(std::sqrt(l1));
            if (len > 0) nx[p] = float(ex / len), ny[p] = float(ey / len);
        }
}

// The gradient direction on the 8-neighbourhood (the nearest of four axes).
void quantise(float nx, float ny, int& dx, int& dy) {
    const float ax = std::abs(nx), ay = std::abs(ny);
    dx = ax >= 0.4142f * ay ? (nx > 0 ? 1 : -1) : 0;
    dy = ay >= 0.4142f * ax ? (ny > 0 ? 1 : -1) : 0;
}

// The strength at (x, y), bilinear between pixels (x, y inside the image).
float sample(const std::vector<float>& mag, int w, int h, double x, double y) {
    x = std::clamp(x, 0.0, double(w - 1));
    y = std::clamp(y, 0.0, double(h - 1));
    const int x0 = std::min(int(x), w - 2), y0 = std::min(int(y), h - 2);
    const double fx = x - x0, fy = y - y0;
    const float* r0 = &mag[size_t(y0) * w + size_t(x0)];
    const float* r1 = r0 + w;
    return float((1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]));
}

// Thinned edge pixels (a maximum of the strength across the edge, along its
// exact normal as Canny's, the border rows left out: the border is in every
// mesh), each localised by a parabola through the strength across it.
// -1: not an edge pixel.
std::vector<int32_t> edge_pixels(const std::vector<float>& mag, const std::vector<float>& nx,
                                 const std::vector<float>& ny, int w, int h, double min_step,
                                 std::vector<EdgePixel>& out) {
    std::vector<int32_t> index(size_t(w) * size_t(h), -1);
    // A step of s between two pixels gives central differences of s / 2.
    const float floor_mag = float(0.5 * min_step);
    for (int y = 1; y + 1 < h; ++y)
        for (int x = 1; x + 1 < w; ++x) {
            const size_t p = size_t(y) * w + x;
            const float m = mag[p];
            if (m < floor_mag) continue;
            const double ux = nx[p], uy = ny[p];
            const float before = sample(mag, w, h, x - ux, y - uy);
            const float after = sample(mag, w, h, x + ux, y + uy);
            // Strictly above the one side, at least the other: a step between
            // two pixels (equal strengths) gives one edge pixel, not two.
            if (!(m > before && m >= after)) continue;
            const double curv = double(before) - 2.0 * m + after;
            double t = curv < 0 ? 0.5 * (double(before) - after) / curv : 0.0;
            t = std::clamp(t, -0.5, 0.5);
            int dx, dy;
            quantise(nx[p], ny[p], dx, dy);
            index[p] = int32_t(out.size());
            out.push_back({float(x + t * ux), float(y + t * uy), int8_t(dx), int8_t(dy), false});
        }
    return index;
}

// A line one pixel wide shows as two edge pixels facing each other across
// it, two pixels apart along the gradient, their colour differences
// opposite, and no gradient between them (the central difference on the
// line is nil). The pair becomes one edge point at the line's middle: the
// structure then draws the line as one segment, the mesh edge a line edge
// is painted along (line_edges.h), not two steps a pixel apart. (Wider
// lines keep both sides: a one-pixel line edge would not draw them.)
void merge_thin_lines(const std::vector<const float*>& planes, const std::vector<float>& mag, int w,
                      std::vector<int32_t>& index, std::vector<EdgePixel>& edges) {
    auto difference = [&](int32_t p, int dx, int dy, std::vector<double>& out) {
        out.clear();
        for (const float* P : planes) out.push_back(double(P[size_t(p + dy * w + dx)]) - P[size_t(p - dy * w - dx)]);
    };
    std::vector<double> dp, dq;
    for (size_t p = 0; p < index.size(); ++p) {
        if (index[p] < 0) continue;
        EdgePixel& e = edges[size_t(index[p])];
        if (e.merged) continue;
        const int x = int(p % size_t(w)), y = int(p / size_t(w));
        {
            const int qx = x + 2 * e.dx, qy = y + 2 * e.dy;
            const int64_t q = int64_t(qy) * w + qx;
            if (qx < 1 || qy < 1 || qx >= w - 1 || q >= int64_t(index.size()) || index[size_t(q)] < 0) continue;
            EdgePixel& f = edges[size_t(index[size_t(q)])];
            if (f.merged) continue;
            const float middle = mag[size_t(int64_t(y + e.dy) * w + x + e.dx)];
            if (middle >= 0.5f * std::min(mag[p], mag[size_t(q)])) continue;
            difference(int32_t(p), e.dx, e.dy, dp);
            difference(int32_t(q), e.dx, e.dy, dq);
            double dot = 0;
            for (size_t c = 0; c < dp.size(); ++c) dot += dp[c] * dq[c];
            if (dot >= 0) continue;
            e.x = 0.5f * (e.x + f.x);
            e.y = 0.5f * (e.y + f.y);
            e.merged = true;
            index[size_t(q)] = -1;
        }
    }
}

// Links edge pixels into chains: from each unvisited one, both ways, the
// next the unvisited neighbour that best continues along the edge (across
// its gradient), while one continues within 66 degrees; across a gap of a
// pixel if none is adjacent.
std::vector<std::vector<int32_t>> link_chains(const std::vector<int32_t>& index, const std::vector<float>& nx,
                                              const std::vector<float>& ny, int w, int h) {
    std::vector<uint8_t> visited(index.size(), 0);
    std::vector<std::vector<int32_t>> chains;
    auto extend = [&](int32_t start, double tx, double ty, std::vector<int32_t>& chain) {
        int32_t p = start;
        for (;;) {
            const int x = p % w, y = p / w;
            int32_t best = -1;
            double best_score = 0.4;  // cos 66 degrees
            double bx = 0, by = 0;
            // The 8-neighbourhood; else a gap of one pixel (a thin line's
            // middles may step by two, merge_thin_lines).
            for (int r = 1; r <= 2 && best < 0; ++r)
            for (int oy = -r; oy <= r; ++oy)
                for (int ox = -r; ox <= r; ++ox) {
                    if (std::max(std::abs(ox), std::abs(oy)) != r) continue;
                    const int qx = x + ox, qy = y + oy;
                    if (qx < 0 || qy < 0 || qx >= w || qy >= h) continue;
                    const int32_t q = qy * w + qx;
                    if (index[size_t(q)] < 0 || visited[size_t(q)]) continue;
                    const double len = std::hypot(double(ox), double(oy));
                    const double score = (ox * tx + oy * ty) / len;
                    if (score > best_score) best_score = score, best = q, bx = ox / len, by = oy / len;
                }
            if (best < 0) return;
            visited[size_t(best)] = 1;
            chain.push_back(best);
            // The tangent at the new pixel, turned to go on the way we came.
            double ux = -double(ny[size_t(best)]), uy = double(nx[size_t(best)]);
            if (ux * bx + uy * by < 0) ux = -ux, uy = -uy;
            tx = ux, ty = uy;
            p = best;
        }
    };
    for (size_t p = 0; p < index.size(); ++p) {
        if (index[p] < 0 || visited[p]) continue;
        visited[p] = 1;
        const double tx = -double(ny[p]), ty = double(nx[p]);
        std::vector<int32_t> forward{int32_t(p)}, backward;
        extend(int32_t(p), tx, ty, forward);
        extend(int32_t(p), -tx, -ty, backward);
        std::vector<int32_t> chain(backward.rbegin(), backward.rend());
        chain.insert(chain.end(), forward.begin(), forward.end());
        chains.push_back(std::move(chain));
    }
    return chains;
}

double distance_to_segment(const SubPoint& p, const SubPoint& a, const SubPoint& b) {
    const double vx = b.x - a.x, vy = b.y - a.y, len2 = vx * vx + vy * vy;
    double t = len2 > 0 ? ((p.x - a.x) * vx + (p.y - a.y) * vy) / len2 : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    return std::hypot(p.x - a.x - t * vx, p.y - a.y - t * vy);
}

// Douglas-Peucker on pts[first .. last]: the kept indices between them.
void simplify(const std::vector<SubPoint>& pts, size_t first, size_t last, double tol, std::vector<size_t>& kept) {
    double worst = -1;
    size_t at = first;
    for (size_t i = first + 1; i < last; ++i) {
        const double d = distance_to_segment(pts[i], pts[first], pts[last]);
        if (d > worst) worst = d, at = i;
    }
    if (worst <= tol) return;
    simplify(pts, first, at, tol, kept);
    kept.push_back(at);
    simplify(pts, at, last, tol, kept);
}

struct Piece {
    SubPoint a, b;
    double length;
};

// Is piece a b a crisp step between two columns (vertical) or two rows,
// as a bar's side on the pixel grid: along the axis within a quarter pixel,
// at a pixel boundary, and at a quarter, half and three quarters of its
// length the pixels on each side of the boundary alike (no anti-aliased
// pixel between the two sides' values)?
bool pixel_step(const std::vector<const float*>& planes, int w, int h, const SubPoint& a, const SubPoint& b,
                bool vertical) {
    const double across_a = vertical ? a.x : a.y, across_b = vertical ? b.x : b.y;
    const double along_a = vertical ? a.y : a.x, along_b = vertical ? b.y : b.x;
    if (std::abs(across_b - across_a) > 0.25 || std::abs(along_b - along_a) < 4) return false;
    const double boundary = 0.5 * (across_a + across_b);
    const double k = std::floor(boundary);  // the step between k and k + 1
    if (std::abs(boundary - k - 0.5) > 0.25) return false;
    const int n = vertical ? w : h;
    if (k < 1 || k + 2 >= n) return false;
    for (double f : {0.25, 0.5, 0.75}) {
        const int along = int(std::lround(along_a + f * (along_b - along_a)));
        auto at = [&](const float* P, int across) {
            return double(vertical ? P[size_t(along) * size_t(w) + size_t(across)] : P[size_t(across) * size_t(w) + size_t(along)]);
        };
        double step = 0, rest = 0;
        for (const float* P : planes) {
            const int c = int(k);
            step += std::abs(at(P, c + 1) - at(P, c));
            rest += std::abs(at(P, c) - at(P, c - 1)) + std::abs(at(P, c + 2) - at(P, c + 1));
        }
        if (!(step > 0 && rest <= 0.05 * step)) return false;
    }
    return true;
}

// Where lines p + s u and q + t v cross (u, v unit); false if they turn by
// under 30 degrees.
bool crossing(const SubPoint& p, double ux, double uy, const SubPoint& q, double vx, double vy, double& s, double& t) {
    const double cross = ux * vy - uy * vx;
    if (std::abs(cross) < 0.5) return false;
    s = ((q.x - p.x) * vy - (q.y - p.y) * vx) / cross;
    t = ((q.x - p.x) * uy - (q.y - p.y) * ux) / cross;
    return true;
}

// The polyline of a simplified chain (pts[kept[0]], pts[kept[1]], ...),
// its corners made sharp. A chain rounds the corners it turns: a piece of
// at most 3 pixels between two of at least 6 that turn by 30 degrees or
// more is that rounding; it goes, and its ends become the point where its
// neighbours' chords cross (when that is within 3 pixels). Near a corner the chain's
// points also scatter, which on a crisp step along a column or a row (a
// bar's side, pixel_step) would put a vertex a pixel off: such a piece
// whose points (but the two at each end) lie within a quarter pixel of a
// line along the axis has its ends where that line crosses its
// neighbours' (or on it). `closed`: the
// chain's last point is its first.
std::vector<SubPoint> fitted_polyline(const std::vector<const float*>& planes, int w, int h,
                                      const std::vector<SubPoint>& pts, std::vector<size_t> kept, bool closed) {
    constexpr double kShort = 3.0;
    std::vector<SubPoint> at(pts.size());  // a vertex's point, where a corner moved it
    std::vector<uint8_t> moved(pts.size(), 0);
    auto dir = [&](size_t i, size_t j, double& ux, double& uy) {
        ux = pts[j].x - pts[i].x;
        uy = pts[j].y - pts[i].y;
        const double l = std::hypot(ux, uy);
        if (l > 0) ux /= l, uy /= l;
        return l;
    };
    for (size_t k = 1; k + 2 < kept.size();) {
        double ux, uy, vx, vy, bx, by;
        const double la = dir(kept[k - 1], kept[k], ux, uy), lb = dir(kept[k], kept[k + 1], bx, by),
                     lc = dir(kept[k + 1], kept[k + 2], vx, vy);
        double s = 0, t = 0;
        if (lb <= kShort && la >= 2 * kShort && lc >= 2 * kShort && crossing(pts[kept[k]], ux, uy, pts[kept[k + 1]], -vx, -vy, s, t) &&
            std::abs(s) <= kShort && std::abs(t) <= kShort) {
            at[kept[k]] = {pts[kept[k]].x + s * ux, pts[kept[k]].y + s * uy};
            moved[kept[k]] = 1;
            kept.erase(kept.begin() + std::ptrdiff_t(k + 1));
            continue;
        }
        ++k;
    }
    auto point = [&](size_t k) { return moved[kept[k]] ? at[kept[k]] : pts[kept[k]]; };
    // Pieces along an axis: their fitted line (a point and a unit direction).
    struct Line {
        bool axis = false;
        double x = 0, y = 0, ux = 0, uy = 0;
    };
    std::vector<Line> lines(kept.size() > 1 ? kept.size() - 1 : 0);
    for (size_t k = 0; k + 1 < kept.size(); ++k) {
        size_t i0 = kept[k], i1 = kept[k + 1];
        if (i1 - i0 >= 6) i0 += 2, i1 -= 2;
        if (i1 - i0 < 3) continue;
        double mx = 0, my = 0;
        for (size_t i = i0; i <= i1; ++i) mx += pts[i].x, my += pts[i].y;
        const double n = double(i1 - i0 + 1);
        mx /= n, my /= n;
        double dev_x = 0, dev_y = 0;  // the largest distance from the vertical and the horizontal line
        for (size_t i = i0; i <= i1; ++i) {
            dev_x = std::max(dev_x, std::abs(pts[i].x - mx));
            dev_y = std::max(dev_y, std::abs(pts[i].y - my));
        }
        Line& l = lines[k];
        const double px = pts[kept[k + 1]].x - pts[kept[k]].x, py = pts[kept[k + 1]].y - pts[kept[k]].y;
        // (Only a crisp step between pixels: an anti-aliased side keeps its
        // chain's own vertices, which measure better there.)
        const SubPoint a = pts[kept[k]], b = pts[kept[k + 1]];
        if (dev_x <= 0.25 && std::abs(py) >= 4 && pixel_step(planes, w, h, {mx, a.y}, {mx, b.y}, true))
            l = {true, mx, my, 0.0, py > 0 ? 1.0 : -1.0};
        else if (dev_y <= 0.25 && std::abs(px) >= 4 && pixel_step(planes, w, h, {a.x, my}, {b.x, my}, false))
            l = {true, mx, my, px > 0 ? 1.0 : -1.0, 0.0};
    }
    auto project = [](const Line& l, const SubPoint& p) {
        const double t = (p.x - l.x) * l.ux + (p.y - l.y) * l.uy;
        return SubPoint{l.x + t * l.ux, l.y + t * l.uy};
    };
    // Vertex k between pieces a (before) and b (after), either possibly none.
    auto vertex = [&](const Line* a, const Line* b, const SubPoint& p) {
        const bool fa = a && a->axis, fb = b && b->axis;
        if (fa && fb) {
            double s = 0, t = 0;
            if (crossing({a->x, a->y}, a->ux, a->uy, {b->x, b->y}, b->ux, b->uy, s, t)) {
                const SubPoint c{a->x + s * a->ux, a->y + s * a->uy};
                if (std::hypot(c.x - p.x, c.y - p.y) <= kShort) return c;
            }
        }
        if (fa) return project(*a, p);
        if (fb) return project(*b, p);
        return p;
    };
    std::vector<SubPoint> out;
    const size_t m = kept.size();
    for (size_t k = 0; k < m; ++k) {
        const Line* before = k > 0 ? &lines[k - 1] : (closed && m > 2 ? &lines.back() : nullptr);
        const Line* after = k + 1 < m ? &lines[k] : (closed && m > 2 ? &lines.front() : nullptr);
        out.push_back(vertex(before, after, point(k)));
    }
    if (closed && m > 2) out.back() = out.front();
    return out;
}

// Corners. An edge's strength falls at a corner, so the chains of its two
// sides stop a pixel or two short of it. Two piece ends that near each
// other, whose pieces (of at least 6 pixels: a curve's short pieces make
// no corner) turn by 30 degrees or more, are moved to where the
// pieces' lines cross, when that is within reach of both: the corner
// itself, shared. Nearest pairs first; each end joins once.
void join_corners(std::vector<Piece>& pieces) {
    constexpr double kReach = 3.0;
    struct End {
        size_t piece;
        bool b;  // the piece's end b (else a)
    };
    auto at = [&](const End& e) -> SubPoint& { return e.b ? pieces[e.piece].b : pieces[e.piece].a; };
    auto other = [&](const End& e) -> const SubPoint& { return e.b ? pieces[e.piece].a : pieces[e.piece].b; };
    std::unordered_map<int64_t, std::vector<uint32_t>> grid;  // 4 x 4 pixel cells -> ends
    std::vector<End> ends;
    auto cell = [](double x, double y) {  // (unsigned arithmetic: ends may lie at negative coordinates)
        return int64_t(uint64_t(int64_t(std::floor(y / 4))) * 0x9E3779B97F4A7C15ull ^ uint64_t(int64_t(std::floor(x / 4))));
    };
    for (size_t i = 0; i < pieces.size(); ++i)
        for (bool b : {false, true}) {
            ends.push_back({i, b});
            const SubPoint& p = at(ends.back());
            grid[cell(p.x, p.y)].push_back(uint32_t(ends.size() - 1));
        }
    struct Pair {
        double d;
        uint32_t e, f;
        SubPoint corner;
    };
    std::vector<Pair> pairs;
    for (uint32_t e = 0; e < ends.size(); ++e) {
        const SubPoint p = at(ends[e]);
        for (int oy = -1; oy <= 1; ++oy)
            for (int ox = -1; ox <= 1; ++ox) {
                auto it = grid.find(cell(p.x + 4 * ox, p.y + 4 * oy));
                if (it == grid.end()) continue;
                for (uint32_t f : it->second) {
                    if (f <= e || ends[f].piece == ends[e].piece) continue;
                    const SubPoint q = at(ends[f]);
                    const double d = std::hypot(q.x - p.x, q.y - p.y);
                    if (d > kReach) continue;
                    // Directions towards the ends.
                    const SubPoint& po = other(ends[e]);
                    const SubPoint& qo = other(ends[f]);
                    double ux = p.x - po.x, uy = p.y - po.y, vx = q.x - qo.x, vy = q.y - qo.y;
                    const double lu = std::hypot(ux, uy), lv = std::hypot(vx, vy);
                    if (lu < 2 * kReach || lv < 2 * kReach) continue;  // (a curve's short pieces: no corner)
                    ux /= lu, uy /= lu, vx /= lv, vy /= lv;
                    double s = 0, t = 0;
                    if (!crossing(p, ux, uy, q, vx, vy, s, t) || std::abs(s) > kReach || std::abs(t) > kReach) continue;
                    pairs.push_back({d, e, f, {p.x + s * ux, p.y + s * uy}});
                }
            }
    }
    std::stable_sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.d < b.d; });
    std::vector<uint8_t> joined(ends.size(), 0);
    for (const Pair& pr : pairs) {
        if (joined[pr.e] || joined[pr.f]) continue;
        joined[pr.e] = joined[pr.f] = 1;
        at(ends[pr.e]) = pr.corner;
        at(ends[pr.f]) = pr.corner;
    }
    for (Piece& pc : pieces) pc.length = std::hypot(pc.b.x - pc.a.x, pc.b.y - pc.a.y);
}

// Is p strictly inside segment (a, b) (on it, not an end)?
bool on_open_segment(const Point& p, const Point& a, const Point& b) {
    if (orient(a, b, p) != 0 || p == a || p == b) return false;
    return std::min(a[0], b[0]) <= p[0] && p[0] <= std::max(a[0], b[0]) && std::min(a[1], b[1]) <= p[1] &&
           p[1] <= std::max(a[1], b[1]);
}

// Do segments (a, b) and (c, d) meet anywhere but at a shared end?
bool segments_conflict(const Point& a, const Point& b, const Point& c, const Point& d) {
    const int64_t o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
    const bool shared = a == c || a == d || b == c || b == d;
    if (o1 == 0 && o2 == 0) {
        // Collinear: they conflict when they overlap beyond a shared end.
        return on_open_segment(c, a, b) || on_open_segment(d, a, b) || on_open_segment(a, c, d) ||
               on_open_segment(b, c, d) || (a == c && b == d) || (a == d && b == c);
    }
    if (shared) return false;
    if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0))) return true;
    // One end on the other segment.
    return on_open_segment(c, a, b) || on_open_segment(d, a, b) || on_open_segment(a, c, d) ||
           on_open_segment(b, c, d);
}
}  // namespace

Structure find_structure(const std::vector<const float*>& planes, int w, int h, const StructureParams& params) {
    Structure out;
    if (w < 3 || h < 3 || planes.empty()) return out;
    std::vector<float> mag, nx, ny;
    gradient_field(planes, w, h, mag, nx, ny);
    std::vector<EdgePixel> edges;
    std::vector<int32_t> index = edge_pixels(mag, nx, ny, w, h, params.min_step, edges);
    if (params.merge_thin_lines) merge_thin_lines(planes, mag, w, index, edges);
    const std::vector<std::vector<int32_t>> chains = link_chains(index, nx, ny, w, h);

    // Each chain simplified: its pieces as pairs of sub-pixel points.
    std::vector<Piece> pieces;
    for (const auto& chain : chains) {
        if (int(chain.size()) < params.min_chain) continue;
        std::vector<SubPoint> pts;
        pts.reserve(chain.size() + 1);
        for (int32_t p : chain) {
            const EdgePixel& e = edges[size_t(index[size_t(p)])];
            pts.push_back({e.x, e.y});
        }
        const int32_t first = chain.front(), last = chain.back();
        const bool closed = std::abs(first % w - last % w) <= 1 && std::abs(first / w - last / w) <= 1;
        std::vector<size_t> kept{0};
        if (closed) {
            // A loop: started at its point farthest from its centroid (a
            // corner, if it has any), split at the point farthest from that.
            double cx = 0, cy = 0;
            for (const SubPoint& q : pts) cx += q.x, cy += q.y;
            cx /= double(pts.size()), cy /= double(pts.size());
            size_t start = 0;
            double start_d = -1;
            for (size_t i = 0; i < pts.size(); ++i) {
                const double d = std::hypot(pts[i].x - cx, pts[i].y - cy);
                if (d > start_d) start_d = d, start = i;
            }
            std::rotate(pts.begin(), pts.begin() + std::ptrdiff_t(start), pts.end());
            pts.push_back(pts.front());
            size_t far = 0;
            double far_d = -1;
            for (size_t i = 1; i + 1 < pts.size(); ++i) {
                const double d = std::hypot(pts[i].x - pts[0].x, pts[i].y - pts[0].y);
                if (d > far_d) far_d = d, far = i;
            }
            simplify(pts, 0, far, params.tolerance, kept);
            kept.push_back(far);
            simplify(pts, far, pts.size() - 1, params.tolerance, kept);
        } else {
            simplify(pts, 0, pts.size() - 1, params.tolerance, kept);
        }
        kept.push_back(pts.size() - 1);
        const std::vector<SubPoint> corners = fitted_polyline(planes, w, h, pts, kept, closed);
        for (size_t k = 0; k + 1 < corners.size(); ++k) {
            const SubPoint& a = corners[k];
            const SubPoint& b = corners[k + 1];
            pieces.push_back({a, b, std::hypot(b.x - a.x, b.y - a.y)});
        }
    }
    join_corners(pieces);
    std::stable_sort(pieces.begin(), pieces.end(), [](const Piece& a, const Piece& b) { return a.length > b.length; });

    // To the lattice, longest first. A point within one pixel (on the
    // 8-neighbourhood) of a point already taken is that point: chains
    // meeting at a corner share it.
    std::unordered_map<int64_t, int32_t> point_at;  // pixel -> index in out.points
    auto lattice = [&](const SubPoint& s) {
        return Point{std::clamp(int32_t(std::lround(s.x)), 0, w - 1), std::clamp(int32_t(std::lround(s.y)), 0, h - 1)};
    };
    auto find_near = [&](const Point& p) {
        auto it = point_at.find(int64_t(p[1]) * w + p[0]);
        if (it != point_at.end()) return it->second;
        for (int oy = -1; oy <= 1; ++oy)
            for (int ox = -1; ox <= 1; ++ox) {
                const int x = p[0] + ox, y = p[1] + oy;
                if (x < 0 || y < 0 || x >= w || y >= h) continue;
                auto n = point_at.find(int64_t(y) * w + x);
                if (n != point_at.end()) return n->second;
            }
        return int32_t(-1);
    };
    for (const Piece& piece : pieces) {
        if (out.segments.size() >= kMaxSegments) break;
        const Point la = lattice(piece.a), lb = lattice(piece.b);
        const int32_t ia = find_near(la), ib = find_near(lb);
        const Point a = ia >= 0 ? out.points[size_t(ia)] : la;
        const Point b = ib >= 0 ? out.points[size_t(ib)] : lb;
        if (a == b) continue;
        bool ok = true;
        for (const auto& s : out.segments)
            if (segments_conflict(a, b, out.points[size_t(s[0])], out.points[size_t(s[1])])) {
                ok = false;
                break;
            }
        // A new end must not lie on an accepted segment, nor the new
        // segment pass through a point already taken.
        for (size_t k = 0; ok && k < out.points.size(); ++k)
            if (on_open_segment(out.points[k], a, b)) ok = false;
        if (!ok) continue;
        auto add = [&](int32_t i, const Point& p) {
            if (i >= 0) return i;
            out.points.push_back(p);
            const int32_t id = int32_t(out.points.size() - 1);
            point_at[int64_t(p[1]) * w + p[0]] = id;
            return id;
        };
        const int32_t sa = add(ia, a), sb = add(ib, b);
        out.segments.push_back({sa, sb});
    }
    return out;
}

}  // namespace gtri
