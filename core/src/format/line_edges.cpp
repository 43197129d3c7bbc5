#include "format/line_edges.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace gtri {

namespace {
// Valley depth bins (unit value range) times touching counts (0, 1, 2+).
constexpr double kValleyBins[3] = {0.03, 0.08, 0.2};
constexpr int kValleyContexts = 4, kTouchContexts = 3;

struct LineFlagModels {
    BitModel flag[kValleyContexts * kTouchContexts];
    std::vector<uint8_t> touching;  // per vertex: lines coded so far (capped at 2)
    explicit LineFlagModels(size_t n) : touching(n, 0) {}
    BitModel& model(const Edge& e, int8_t valley) {
        const int t = std::min(2, touching[size_t(e[0])] + touching[size_t(e[1])]);
        return flag[valley * kTouchContexts + t];
    }
    void update(const Edge& e) {
        for (int32_t v : e) touching[size_t(v)] = uint8_t(std::min(2, touching[size_t(v)] + 1));
    }
};
}  // namespace

std::vector<int8_t> line_flag_contexts(const TriMesh& m, const std::vector<int32_t>& q0, double step0) {
    std::vector<TriMesh::ListedEdge> listed;
    m.list_interior_edges(listed);
    std::vector<int8_t> ctx(listed.size(), -1);
    for (size_t k = 0; k < listed.size(); ++k) {
        const TriMesh::ListedEdge& e = listed[k];
        const Point& a = m.vertices[size_t(e.a)];
        const Point& b = m.vertices[size_t(e.b)];
        if (std::abs(a[0] - b[0]) <= 1 && std::abs(a[1] - b[1]) <= 1) continue;
        const size_t t = size_t(e.he / 3);
        const int i = e.he % 3;
        const int32_t c = m.tris[t][size_t(i)];
        const auto& U = m.tris[size_t(m.nbr[t][size_t(i)])];
        int32_t d = U[0];
        for (int32_t v : U)
            if (v != e.a && v != e.b) d = v;
        const double ends = double(q0[size_t(e.a)]) + double(q0[size_t(e.b)]);
        const double sides = double(q0[size_t(c)]) + double(q0[size_t(d)]);
        const double depth = std::fabs(sides - ends) * 0.5 * step0;
        int bin = 0;
        while (bin < kValleyContexts - 1 && depth >= kValleyBins[bin]) ++bin;
        ctx[k] = int8_t(bin);
    }
    return ctx;
}

bool encode_line_flags(RangeEncoder& rc, const std::vector<Edge>& edges, const std::vector<int8_t>& contexts,
                       size_t vertices, const std::vector<uint8_t>& line) {
    LineFlagModels m(vertices);
    for (size_t i = 0; i < edges.size(); ++i) {
        if (contexts[i] < 0) {
            if (line[i]) return false;  // no pixels, no line
            continue;
        }
        const int bit = line[i] ? 1 : 0;
        rc.encode(m.model(edges[i], contexts[i]), bit);
        if (bit) m.update(edges[i]);
    }
    return true;
}

bool decode_line_flags(RangeDecoder& rc, const std::vector<Edge>& edges, const std::vector<int8_t>& contexts,
                       size_t vertices, std::vector<uint8_t>& line) {
    LineFlagModels m(vertices);
    line.assign(edges.size(), 0);
    for (size_t i = 0; i < edges.size(); ++i) {
        if (contexts[i] < 0) continue;
        const int bit = rc.decode(m.model(edges[i], contexts[i]));
        if (rc.overrun()) return false;
        line[i] = uint8_t(bit);
        if (bit) m.update(edges[i]);
    }
    return true;
}

VertexGraph line_graph(const std::vector<Edge>& edges, const std::vector<uint8_t>& line, size_t vertices) {
    // Lines by end point (CSR), then each line's lines through either end.
    std::vector<int32_t> ends;  // edge index of each line, in flag order
    for (size_t i = 0; i < edges.size() && i < line.size(); ++i)
        if (line[i]) ends.push_back(int32_t(i));
    std::vector<int32_t> first(vertices + 1, 0);
    for (int32_t i : ends)
        for (int32_t v : edges[size_t(i)]) ++first[size_t(v) + 1];
    for (size_t v = 0; v < vertices; ++v) first[v + 1] += first[v];
    std::vector<int32_t> at(static_cast<size_t>(first[vertices]));
    {
        std::vector<int32_t> fill(first.begin(), first.end() - 1);
        for (size_t k = 0; k < ends.size(); ++k)
            for (int32_t v : edges[size_t(ends[k])]) at[size_t(fill[size_t(v)]++)] = int32_t(k);
    }
    VertexGraph g;
    g.start.assign(ends.size() + 1, 0);
    for (size_t k = 0; k < ends.size(); ++k) {
        const size_t from = g.list.size();
        for (int32_t v : edges[size_t(ends[k])])
            for (int32_t j = first[size_t(v)]; j < first[size_t(v) + 1]; ++j)
                if (size_t(at[size_t(j)]) != k) g.list.push_back(at[size_t(j)]);
        std::sort(g.list.begin() + ptrdiff_t(from), g.list.end());
        g.list.erase(std::unique(g.list.begin() + ptrdiff_t(from), g.list.end()), g.list.end());
        g.start[k + 1] = int32_t(g.list.size());
    }
    return g;
}

void paint_lines(const TriMesh& mesh, const std::vector<Edge>& edges, const std::vector<uint8_t>& line,
                 const std::vector<std::vector<float>>& values, int w, int h, float* planes) {
    const size_t gn = size_t(w) * size_t(h);
    size_t k = 0;
    for (size_t i = 0; i < edges.size() && i < line.size(); ++i) {
        if (!line[i]) continue;
        for (size_t c = 0; c < values.size(); ++c) {
            const float v = values[c][k];
            float* plane = planes + c * gn;
            for_each_line_pixel(mesh.vertices[size_t(edges[i][0])], mesh.vertices[size_t(edges[i][1])],
                                [&](int x, int y) { plane[size_t(y) * size_t(w) + size_t(x)] = v; });
        }
        ++k;
    }
}

LineChoice choose_line_edges(const TriMesh& mesh, const std::vector<Edge>& edges,
                             const std::vector<const float*>& image, const float* rendered, int w,
                             int h, const LinePrice& price) {
    const size_t channels = image.size();
    const size_t gn = size_t(w) * size_t(h);
    const double cost = price.bit_price * (price.flag_bits + double(channels) * price.value_bits);
    LineChoice out;
    out.values.resize(channels);
    std::vector<size_t> pixels;
    std::vector<int32_t> q(channels);
    for (size_t i = 0; i < edges.size(); ++i) {
        pixels.clear();
        for_each_line_pixel(mesh.vertices[size_t(edges[i][0])], mesh.vertices[size_t(edges[i][1])],
                            [&](int x, int y) { pixels.push_back(size_t(y) * size_t(w) + size_t(x)); });
        if (pixels.empty()) continue;
        double gain = 0;
        for (size_t c = 0; c < channels; ++c) {
            const float* f = image[c];
            const float* r = rendered + c * gn;
            double sum = 0;
            for (size_t p : pixels) sum += f[p];
            static const Snaps kNone;
            const Snaps& snaps = c < price.snaps.size() ? price.snaps[c] : kNone;
            q[c] = nearest_level(snaps, price.step[c], sum / double(pixels.size()));
            const double v = snapped_value(snaps, price.step[c], q[c]);
            double g = 0;
            for (size_t p : pixels) {
                const double before = double(f[p]) - double(r[p]), after = double(f[p]) - v;
                g += before * before - after * after;
            }
            gain += price.weight[c] * g;
        }
        if (gain <= cost) continue;
        if (out.line.empty()) out.line.assign(edges.size(), 0);
        out.line[i] = 1;
        for (size_t c = 0; c < channels; ++c) out.values[c].push_back(q[c]);
        ++out.lines;
        out.gain += gain;
    }
    if (out.lines == 0) out.values.clear();
    return out;
}

}  // namespace gtri
