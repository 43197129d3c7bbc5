#include "enc/sharp_edge_rd.h"

#include <algorithm>
#include <cmath>

#include "enc/spd_solver.h"
#include "format/wedges.h"

namespace gtri {

namespace {

// Rounds of drops and refits (each drops an independent set; a dense
// cluster of proposals takes several).
constexpr int kRounds = 8;

// Static code length of a residual of r steps under the coefficient coder's
// binarisation (zero flag, sign, Exp-Golomb magnitude).
double residual_bits(double r) {
    const double a = std::fabs(std::round(r));
    if (a < 1.0) return 1.0;
    return 3.0 + 2.0 * std::floor(std::log2(a));
}

// The unknowns an unflagged edge would merge: at each end, the corners of
// its two triangles there, when they are different wedges.
struct Merge {
    int pairs = 0;
    int32_t x[2] = {0, 0}, y[2] = {0, 0};
};

Merge merges_of(const TriMesh& mesh, const Wedges& w, const Edge& e) {
    Merge m;
    int t, i;
    if (!mesh.find_edge(e[0], e[1], t, i)) return m;
    const int u = mesh.nbr[size_t(t)][size_t(i)];
    if (u < 0) return m;
    for (int32_t v : e) {
        int kt = 0, ku = 0;
        while (mesh.tris[size_t(t)][size_t(kt)] != v) ++kt;
        while (mesh.tris[size_t(u)][size_t(ku)] != v) ++ku;
        const int32_t a = w.corner[size_t(t)][size_t(kt)], b = w.corner[size_t(u)][size_t(ku)];
        if (a == b) continue;
        m.x[m.pairs] = std::min(a, b);
        m.y[m.pairs] = std::max(a, b);  // the extra wedge: the one a merge saves
        ++m.pairs;
    }
    return m;
}

// Rise of the squared error of channel values `a` when each pair of `m`
// takes one common value (the best one), every other value held.
// With d the change of the values, the rise is d^T Phi d.
double merge_rise(const Eigen::SparseMatrix<double>& G, const Merge& m, const std::vector<double>& a) {
    int32_t s[4];
    int group[4], n = 0;
    for (int k = 0; k < m.pairs; ++k) {
        s[n] = m.x[k], group[n++] = k;
        s[n] = m.y[k], group[n++] = k;
    }
    double phi[4][4];
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) phi[i][j] = G.coeff(s[i], s[j]);
    // Minimise (U t - c)^T Phi (U t - c) over the group values t.
    double A[2][2] = {{0, 0}, {0, 0}}, y[2] = {0, 0}, cc = 0;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            A[group[i]][group[j]] += phi[i][j];
            y[group[i]] += phi[i][j] * a[size_t(s[j])];
            cc += a[size_t(s[i])] * phi[i][j] * a[size_t(s[j])];
        }
    double best;
    if (m.pairs == 1) {
        best = A[0][0] > 0 ? y[0] * y[0] / A[0][0] : 0.0;
    } else {
        const double det = A[0][0] * A[1][1] - A[0][1] * A[1][0];
        if (!(det > 0)) return 0.0;
        best = (A[1][1] * y[0] * y[0] - 2.0 * A[0][1] * y[0] * y[1] + A[0][0] * y[1] * y[1]) / det;
    }
    return std::max(0.0, cc - best);
}

// Bits of unknown v's value in its channel: its residual against the mean of
// its neighbours' values (what the coefficient coder will predict, near enough).
double value_bits(const VertexGraph& g, const std::vector<double>& a, int32_t v, double step) {
    double sum = 0;
    int n = 0;
    for (int32_t e = g.start[size_t(v)]; e < g.start[size_t(v) + 1]; ++e) {
        sum += a[size_t(g.list[size_t(e)])];
        ++n;
    }
    const double pred = n > 0 ? sum / n : 0.0;
    return residual_bits((a[size_t(v)] - pred) / step);
}

// The spline of `w` refitted on the coarser wedges `merged` (every wedge of
// `merged` a union of wedges of `w`): Phi' = P^T Phi P, F' = P^T Phi a.
bool refit_merged(const TriMesh& mesh, const Wedges& w, const Wedges& merged, SharpSpline& s) {
    std::vector<int32_t> to(size_t(w.unknowns), -1);
    for (size_t t = 0; t < mesh.tris.size(); ++t)
        for (int k = 0; k < 3; ++k) to[size_t(w.corner[t][size_t(k)])] = merged.corner[t][size_t(k)];
    for (int32_t x : to)
        if (x < 0) return false;
    std::vector<Eigen::Triplet<double>> pt;
    pt.reserve(to.size());
    for (size_t i = 0; i < to.size(); ++i) pt.emplace_back(int(i), to[i], 1.0);
    Eigen::SparseMatrix<double> P(w.unknowns, merged.unknowns);
    P.setFromTriplets(pt.begin(), pt.end());
    Eigen::SparseMatrix<double> G = P.transpose() * s.gram * P;
    // Conjugate gradients from the merged values: the change is local, so a
    // few iterations land where a factorisation would (Jacobi scaling keeps
    // the pixel-less wedges' weak ties in range). Past four channels one
    // factorisation serves them all (spd_solver.h).
    SpdSolver solver(G, 1e-9, 400, int(s.coefficients.size()));
    const Eigen::VectorXd diag = s.gram.diagonal();
    const Eigen::VectorXd weight = P.transpose() * diag;
    for (auto& a : s.coefficients) {
        const Eigen::Map<const Eigen::VectorXd> old(a.data(), Eigen::Index(a.size()));
        const Eigen::VectorXd F = P.transpose() * (s.gram * old);
        // Start: each merged value the weighted mean of the values it joins.
        Eigen::VectorXd guess = P.transpose() * old.cwiseProduct(diag);
        for (Eigen::Index i = 0; i < guess.size(); ++i) guess[i] = weight[i] > 0 ? guess[i] / weight[i] : 0.0;
        Eigen::VectorXd x;
        if (!solver.solve(F, x, &guess)) return false;
        a.assign(x.data(), x.data() + x.size());
    }
    s.gram = std::move(G);
    return true;
}

}  // namespace

bool prune_sharp_edges(const TriMesh& mesh, const std::vector<uint8_t>& sharp,
                       const std::vector<std::vector<double>>& coefficients, const Eigen::SparseMatrix<double>& gram,
                       const SharpEdgePrice& price, SharpSpline& out) {
    out.sharp = sharp;
    out.coefficients = coefficients;
    out.gram = gram;
    Wedges w = build_wedges(mesh, out.sharp);
    out.graph = unknown_graph(w);
    const size_t nc = coefficients.size();
    if (sharp.empty() || price.step.size() < nc || price.lambda.size() < nc || price.weight.size() < nc) return true;
    const std::vector<Edge> edges = interior_edges(mesh);
    if (edges.size() != sharp.size()) return false;

    struct Drop {
        double margin;
        size_t edge;
    };
    for (int round = 0; round < kRounds; ++round) {
        std::vector<Drop> drops;
        for (size_t e = 0; e < edges.size(); ++e) {
            if (!out.sharp[e]) continue;
            const Merge m = merges_of(mesh, w, edges[e]);
            double rise = 0, saved = price.flag_cost;
            for (size_t c = 0; c < nc && m.pairs > 0; ++c) {
                rise += price.weight[c] * merge_rise(out.gram, m, out.coefficients[c]);
                for (int k = 0; k < m.pairs; ++k)
                    saved += price.weight[c] * price.lambda[c] *
                             value_bits(out.graph, out.coefficients[c], m.y[k], price.step[c]);
            }
            if (rise < saved) drops.push_back({rise - saved, e});
        }
        if (drops.empty()) break;
        std::sort(drops.begin(), drops.end(), [](const Drop& a, const Drop& b) {
            return a.margin < b.margin || (a.margin == b.margin && a.edge < b.edge);
        });
        // An independent set: no two dropped edges share a vertex, so no two
        // drops merge the same values (their estimates interact only through
        // neighbouring values, which the refit then settles).
        std::vector<uint8_t> touched(mesh.vertices.size(), 0);
        for (const Drop& d : drops) {
            const Edge& e = edges[d.edge];
            if (touched[size_t(e[0])] || touched[size_t(e[1])]) continue;
            touched[size_t(e[0])] = touched[size_t(e[1])] = 1;
            out.sharp[d.edge] = 0;
        }
        Wedges merged = build_wedges(mesh, out.sharp);
        if (!refit_merged(mesh, w, merged, out)) return false;
        w = std::move(merged);
        out.graph = unknown_graph(w);
    }
    if (std::none_of(out.sharp.begin(), out.sharp.end(), [](uint8_t b) { return b != 0; })) out.sharp.clear();
    return true;
}

}  // namespace gtri
