#include "enc/fit_builder.h"

#include <algorithm>

#include "common/constrained_delaunay.h"
#include "common/delaunay.h"
#include "common/morton.h"
#include "common/position_grid.h"
#include "enc/edge_optimizer.h"
#include "enc/encode_config.h"
#include "enc/greedy_sampling.h"
#include "enc/sharp_edges.h"
#include "enc/structure.h"
#include "enc/spline_fit.h"
#include "enc/vertex_relocation.h"
#include "format/position_coder.h"
#include "format/wedges.h"
#include "geodesic/coarse_seeds.h"
#include "geodesic/corner_seeds.h"
#include "geodesic/metric.h"

namespace gtri {

// Puts a mesh on the canonical (Morton) vertex order the file uses.
TriMesh to_canonical_order(const TriMesh& in) {
    std::vector<int32_t> order(in.vertices.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = int32_t(i);
    std::sort(order.begin(), order.end(), [&](int32_t a, int32_t b) {
        return morton_key(in.vertices[size_t(a)]) < morton_key(in.vertices[size_t(b)]);
    });
    std::vector<int32_t> rank(order.size());
    TriMesh out;
    out.vertices.resize(order.size());
    for (size_t i = 0; i < order.size(); ++i) {
        rank[size_t(order[i])] = int32_t(i);
        out.vertices[i] = in.vertices[size_t(order[i])];
    }
    out.tris = in.tris;
    for (auto& t : out.tris)
        for (auto& v : t) v = rank[size_t(v)];
    out.build_adjacency();
    return out;
}

FitBuilder::FitBuilder(CandidateSetup& setup)
    : s_(setup), params_(setup.params), L_(setup.layout()), planes_(setup.image->planes),
      moments_(setup.image->moments.get()), inner_threads_(setup.inner_threads), position_shift_(setup.position_shift),
      relocation_gain_(setup.relocation_gain) {}

int FitBuilder::seed_grid_factor() const { return int64_t(L_.grid_w) * L_.grid_h > kHugeImagePixels ? 4 : 2; }

int FitBuilder::relocation_cycles() const {
    return int64_t(L_.grid_w) * L_.grid_h > kHugeImagePixels ? 0 : kRelocationCycles;
}

void FitBuilder::sample(int count) {
    requested_samples_ = count;
    if (params_.vertices == 4 && params_.mesh == MeshMode::Adaptive) {
        // The four corners alone (the mesh under a photograph's texture
        // layer or a palette layer): every sampler starts from them, so no
        // metric, seeds or error-driven pass is needed to find them (at
        // 2048² they were a third of a photograph's encode).
        const int32_t w = L_.grid_w, h = L_.grid_h;
        samples_.clear();
        for (int32_t p : {int32_t(0), w - 1, (h - 1) * w, (h - 1) * w + w - 1})
            if (std::find(samples_.begin(), samples_.end(), p) == samples_.end()) samples_.push_back(p);
        constraints_.clear();
        return;
    }
    const double alpha = params_.anisotropy >= 0 ? params_.anisotropy
                         : params_.mesh == MeshMode::Adaptive ? 0.75 : 1.5;
    // The mesher keeps what it needs of the metric (its stencils); the
    // metric itself goes as soon as the mesher is built.
    // (The adaptive mesh's seeds are shared by candidates on either
    // lattice, so they are drawn on every pixel and moved onto the
    // lattice by the sampling: the same seeds whichever candidate asks.)
    auto make_mesher = [&](int lattice_shift) {
        auto mesher = std::make_unique<FarthestPointMesher>(
            make_metric(planes_, L_.grid_w, L_.grid_h, codec_metric_params(alpha)));
        mesher->set_lattice(lattice_shift);
        return mesher;
    };
    if (params_.mesh == MeshMode::Adaptive) {
        // A few geodesic farthest points to start, then error-driven.
        auto seeds_for = [&](int divisor) { return std::min(count, std::max(16, count / divisor)); };
        const int seed_count = seeds_for(s_.seed_divisor);
        auto draw = [&](int n) {
            // The fastest effort draws them on a coarser grid.
            if (params_.effort <= 1) {
                std::vector<int32_t> coarse =
                    coarse_farthest_points(planes_, L_.grid_w, L_.grid_h, alpha, n, seed_grid_factor());
                if (!coarse.empty()) return coarse;
            }
            std::unique_ptr<FarthestPointMesher> mesher = make_mesher(0);
            mesher->sample(n);
            // The adaptive mesh needs no geodesics past its seeds: the
            // engine (about 60 bytes a pixel) goes before the error-driven part.
            return mesher->samples();
        };
        const std::vector<int32_t> seeds =
            s_.seed_cache ? s_.seed_cache->get(seed_count, seeds_for(s_.seed_cache->densest_divisor()), draw)
                        : draw(seed_count);
        std::vector<int32_t> initial = seeds;
        if (s_.structure != StructureMode::Off && position_shift_ == 0) {
            // The image's corners, then the structure's points, most
            // important first, then the seeds; the segments are edges as
            // soon as both ends are vertices.
            const int w = L_.grid_w, h = L_.grid_h;
            StructureParams sp;
            sp.min_step = params_.edge_threshold;
            sp.merge_thin_lines = s_.structure == StructureMode::Lines;
            const Structure st = find_structure(planes_, w, h, sp);
            initial = {0, w - 1, (h - 1) * w, (h - 1) * w + w - 1};
            for (const Point& p : st.points) initial.push_back(p[1] * w + p[0]);
            initial.insert(initial.end(), seeds.begin(), seeds.end());
            constraints_.clear();
            for (const auto& seg : st.segments) {
                const Point& a = st.points[size_t(seg[0])];
                const Point& b = st.points[size_t(seg[1])];
                constraints_.push_back({a[1] * w + a[0], b[1] * w + b[0]});
            }
        }
        samples_ = error_driven_sampling(*moments_, initial, count, params_.edges ? params_.edge_threshold : 0.0,
                                         inner_threads_, position_shift_, constraints_.empty() ? nullptr : &constraints_);
        if (!constraints_.empty()) {
            sample_index_.assign(size_t(L_.grid_w) * size_t(L_.grid_h), -1);
            for (size_t i = 0; i < samples_.size(); ++i) sample_index_[size_t(samples_[i])] = int32_t(i);
        }
        if (params_.vertices > 0 && int(samples_.size()) < count) {
            // The fit became exact before `count`; an exact vertex count
            // was asked for, so farthest points make up the rest.
            std::unique_ptr<FarthestPointMesher> fill = make_mesher(position_shift_);
            fill->sample(count);
            std::vector<char> used(size_t(L_.grid_w) * L_.grid_h, 0);
            for (int32_t p : samples_) used[size_t(p)] = 1;
            const PositionGrid grid(L_.grid_w, L_.grid_h, position_shift_);
            for (int32_t sample : fill->samples())
                if (const int32_t p = grid.nearest(sample); int(samples_.size()) < count && !used[size_t(p)]) {
                    used[size_t(p)] = 1;
                    samples_.push_back(p);
                }
        }
    } else {
        // Auto's geodesic candidates start from the image's corner
        // points (corner_seeds.h); `gtri:mesh geodesic` keeps the paper's.
        // (Found before the mesher exists: their 32 bytes a pixel are
        // gone before its engine's.)
        std::vector<int32_t> initial;
        if (s_.corner_seeds) initial = corner_points(planes_, L_.grid_w, L_.grid_h, std::min(count / 4, kMaxCornerSeeds));
        mesher_ = make_mesher(position_shift_);
        mesher_->sample(count, initial);
        samples_ = mesher_->samples();
    }
}

std::shared_ptr<Fit> FitBuilder::build(int m, FitKind kind) {
    auto f = std::make_shared<Fit>();
    TriMesh target;
    if (samples_kind(kind)) {
        std::vector<Point> pts;
        const auto& S = samples_;
        for (int i = 0; i < m; ++i) pts.push_back({S[size_t(i)] % L_.grid_w, S[size_t(i)] / L_.grid_w});
        target.vertices = pts;
    } else {
        MeshingResult r = kind == FitKind::GeodesicExact ? mesher_->mesh_exact(m) : mesher_->mesh(m);
        target = std::move(r.mesh);
        f->fallback = r.fallback;
        f->repairs = r.repairs;
    }
    std::vector<Point> pts = target.vertices;
    sort_canonical(pts);
    if (pts.size() != target.vertices.size() || !delaunay_triangulate(pts, f->dt)) return nullptr;
    f->mesh = f->dt;
    if (kind == FitKind::SamplesDelaunay && !constraints_.empty()) {
        SplineSums sums;
        if (!build_structure_mesh(m, *f, sums)) return nullptr;
        return finish_fit(f, sums) ? f : nullptr;
    }
    if (!samples_kind(kind) && params_.mesh == MeshMode::Geodesic) {
        // Connectivity: rounds of flips from the Delaunay triangulation
        // towards the geodesic mesh; the mesh they reach is the one coded.
        TriMesh g = to_canonical_order(target);
        f->flips = plan_flip_rounds(f->mesh, g, f->flip_rounds, flip_visit_for_version(kWriteVersion));
    }
    SplineSums sums = spline_sums(f->mesh, *moments_, inner_threads_);
    if (!fit_spline(f->mesh, build_wedges(f->mesh, {}), sums, L_.grid_w, L_.grid_h, planes_, f->coefficients, &f->gram))
        return nullptr;
    // Data-dependent flips: rounds towards the image on m, each refitted.
    auto flip_to_image = [&](TriMesh& m, SplineSums& m_sums, bool& flipped) {
        for (int round = 0; round < 2; ++round) {
            if (optimize_edges_for_fit(m, *moments_, f->coefficients, 2) == 0) break;
            m_sums = spline_sums(m, *moments_, inner_threads_);
            if (!fit_spline(m, build_wedges(m, {}), m_sums, L_.grid_w, L_.grid_h, planes_, f->coefficients,
                            &f->gram))
                return false;
            flipped = true;
        }
        return true;
    };
    // Moves m's vertices (move_vertices); on a move, f->dt becomes the
    // Delaunay triangulation of the new positions and m is put on their
    // canonical order (its coefficients are stale then).
    auto relocate = [&](TriMesh& m) {
        if (relocation_gain_ < 0) return 0;
        const int moved = move_vertices(m, f->coefficients);
        if (moved <= 0) return moved;
        m = to_canonical_order(m);
        std::vector<Point> pts = m.vertices;
        return delaunay_triangulate(pts, f->dt) ? 1 : -1;
    };
    if (params_.mesh == MeshMode::Adaptive && kind != FitKind::SamplesPlain) {
        // Flip towards the image, refit, and code the flips as rounds.
        TriMesh target = f->mesh;
        SplineSums target_sums;
        bool flipped = false;
        if (!flip_to_image(target, target_sums, flipped)) return nullptr;
        for (int cycle = 0; cycle < relocation_cycles(); ++cycle) {
            const int moved = relocate(target);
            if (moved < 0) return nullptr;
            if (moved == 0) break;
            // The flips again, from the new positions' Delaunay triangulation.
            target = f->dt;
            target_sums = spline_sums(target, *moments_, inner_threads_);
            if (!fit_spline(target, build_wedges(target, {}), target_sums, L_.grid_w, L_.grid_h, planes_,
                            f->coefficients, &f->gram))
                return nullptr;
            if (!flip_to_image(target, target_sums, flipped)) return nullptr;
            flipped = true;  // (the start moved: the rounds are new even without flips)
        }
        if (flipped) {
            f->mesh = f->dt;
            f->flips = plan_flip_rounds(f->mesh, target, f->flip_rounds, flip_visit_for_version(kWriteVersion));
            // The rounds reach the target (its triangles, stored in
            // another order) nearly always: its fit stands, its sums carry over.
            if (!carry_sums(target, target_sums, f->mesh, sums)) {
                sums = spline_sums(f->mesh, *moments_, inner_threads_);
                if (!fit_spline(f->mesh, build_wedges(f->mesh, {}), sums, L_.grid_w, L_.grid_h, planes_,
                                f->coefficients, &f->gram))
                    return nullptr;
            }
        }
    } else if (!samples_kind(kind)) {
        // The geodesic mesh's vertices moved, its connectivity kept: the
        // rounds now run from the new positions' Delaunay triangulation.
        for (int cycle = 0; cycle < relocation_cycles(); ++cycle) {
            TriMesh target = f->mesh;
            const int moved = relocate(target);
            if (moved < 0) return nullptr;
            if (moved == 0) break;
            f->mesh = f->dt;
            f->flips = plan_flip_rounds(f->mesh, target, f->flip_rounds, flip_visit_for_version(kWriteVersion));
            sums = spline_sums(f->mesh, *moments_, inner_threads_);
            if (!fit_spline(f->mesh, build_wedges(f->mesh, {}), sums, L_.grid_w, L_.grid_h, planes_,
                            f->coefficients, &f->gram))
                return nullptr;
        }
    }
    return finish_fit(f, sums) ? f : nullptr;
}

int FitBuilder::move_vertices(TriMesh& m, std::vector<std::vector<double>>& coefficients) {
    std::vector<uint8_t> sharp;
    if (params_.edges) sharp = choose_sharp_edges(m, *moments_, params_.edge_threshold, inner_threads_);
    if (std::none_of(sharp.begin(), sharp.end(), [](uint8_t b) { return b != 0; }))
        return int(relocate_vertices(m, *moments_, coefficients, kRelocationPasses, kRelocationSteps,
                                     relocation_gain_, position_shift_));
    const Wedges w = build_wedges(m, sharp);
    std::vector<std::vector<double>> coef;
    if (!fit_spline(m, w, spline_sums(m, *moments_, inner_threads_), L_.grid_w, L_.grid_h, planes_, coef)) return -1;
    return int(relocate_vertices(m, *moments_, coef, kRelocationPasses, kRelocationSteps, relocation_gain_,
                                 position_shift_, &w));
}

bool FitBuilder::finish_fit(const std::shared_ptr<Fit>& f, const SplineSums& sums) {
    if (params_.edges) {
        // The proposed sharp edges; run() keeps those that pay at its step.
        std::vector<uint8_t> sharp =
            choose_sharp_edges(f->mesh, *moments_, params_.edge_threshold, inner_threads_);
        if (std::any_of(sharp.begin(), sharp.end(), [](uint8_t b) { return b != 0; })) {
            std::vector<std::vector<double>> coef;
            if (!fit_spline(f->mesh, build_wedges(f->mesh, sharp), sums, L_.grid_w, L_.grid_h, planes_, coef, &f->gram))
                return false;
            f->sharp = std::move(sharp);
            f->coefficients = std::move(coef);
        }
    }
    f->graph = unknown_graph(build_wedges(f->mesh, f->sharp));
    f->position_prior = choose_position_prior(f->dt.vertices, L_.grid_w, L_.grid_h, position_shift_);
    return true;
}

bool FitBuilder::build_structure_mesh(int m, Fit& f, SplineSums& sums) {
    const int w = L_.grid_w;
    std::vector<Point> pts;
    for (int i = 0; i < m; ++i) pts.push_back({samples_[size_t(i)] % w, samples_[size_t(i)] / w});
    std::vector<std::array<int32_t, 2>> segments, constrained;
    for (const auto& c : constraints_) {
        const int32_t a = sample_index_[size_t(c[0])], b = sample_index_[size_t(c[1])];
        if (a >= 0 && b >= 0 && a < m && b < m) segments.push_back({a, b});
    }
    TriMesh cdt;
    // (The structure's segments never cross, but a triangulation without
    // them is the fallback.)
    if (!constrained_delaunay_triangulate(pts, segments, cdt, &constrained) &&
        !constrained_delaunay_triangulate(pts, {}, cdt, &constrained))
        return false;
    // The segments, or their pieces where fill vertices landed on them.
    LockedEdges locked;
    locked.width = w;
    for (const auto& e : constrained) locked.add(pts[size_t(e[0])], pts[size_t(e[1])]);
    locked.finish();
    TriMesh target = to_canonical_order(cdt);
    SplineSums target_sums = spline_sums(target, *moments_, inner_threads_);
    if (!fit_spline(target, build_wedges(target, {}), target_sums, L_.grid_w, L_.grid_h, planes_, f.coefficients,
                    &f.gram))
        return false;
    // Towards the image, the segments kept (two rounds, each refitted).
    auto flip_to_image = [&] {
        for (int round = 0; round < 2; ++round) {
            if (optimize_edges_for_fit(target, *moments_, f.coefficients, 2, &locked) == 0) break;
            target_sums = spline_sums(target, *moments_, inner_threads_);
            if (!fit_spline(target, build_wedges(target, {}), target_sums, L_.grid_w, L_.grid_h, planes_,
                            f.coefficients, &f.gram))
                return false;
        }
        return true;
    };
    if (!flip_to_image()) return false;
    // The vertices relocated (the structure's too: a corner rounded to the
    // wrong pixel moves onto the right one), the connectivity kept, so the
    // segments move with their ends; then the flips again.
    for (int cycle = 0; cycle < relocation_cycles() && relocation_gain_ >= 0; ++cycle) {
        std::vector<std::array<int32_t, 2>> kept;  // the locked edges by their vertices
        for (const auto& T : target.tris)
            for (int i = 0; i < 3; ++i) {
                const int32_t a = T[size_t(i)], b = T[size_t((i + 1) % 3)];
                if (a < b && locked.contains(target.vertices[size_t(a)], target.vertices[size_t(b)]))
                    kept.push_back({a, b});
            }
        const int moved = move_vertices(target, f.coefficients);
        if (moved < 0) return false;
        if (moved == 0) break;
        locked.keys.clear();
        for (const auto& e : kept) locked.add(target.vertices[size_t(e[0])], target.vertices[size_t(e[1])]);
        locked.finish();
        target = to_canonical_order(target);
        if (!delaunay_triangulate(target.vertices, f.dt)) return false;
        target_sums = spline_sums(target, *moments_, inner_threads_);
        if (!fit_spline(target, build_wedges(target, {}), target_sums, L_.grid_w, L_.grid_h, planes_,
                        f.coefficients, &f.gram))
            return false;
        if (!flip_to_image()) return false;
    }
    // The file codes it as flips from the Delaunay triangulation.
    f.mesh = f.dt;
    f.flips = plan_flip_rounds(f.mesh, target, f.flip_rounds, flip_visit_for_version(kWriteVersion));
    if (!carry_sums(target, target_sums, f.mesh, sums)) {
        sums = spline_sums(f.mesh, *moments_, inner_threads_);
        if (!fit_spline(f.mesh, build_wedges(f.mesh, {}), sums, L_.grid_w, L_.grid_h, planes_, f.coefficients,
                        &f.gram))
            return false;
    }
    return true;
}

}  // namespace gtri
