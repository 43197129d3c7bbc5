// The encoder: sampling, triangulation, fit, quantisation and the
// rate-distortion search over vertex count and quantiser step.
#include <algorithm>
#include <atomic>
#include <functional>
#include <cmath>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <new>
#include <thread>
#include <tuple>

#include "geodesic/coarse_seeds.h"
#include "geodesic/corner_seeds.h"
#include "format/container.h"
#include "common/delaunay.h"
#include "geodesic/fast_marching.h"
#include "gtri/codec.h"
#include "enc/edge_optimizer.h"
#include "enc/greedy_sampling.h"
#include "format/line_edges.h"
#include "geodesic/meshing.h"
#include "enc/encoder_testing.h"
#include "geodesic/metric.h"
#include "format/payload.h"
#include "enc/plane_moments.h"
#include "common/planes.h"
#include "format/position_coder.h"
#include "common/position_grid.h"
#include "enc/quantizer.h"
#include "common/raster.h"
#include "geodesic/sampling.h"
#include "enc/sharp_edges.h"
#include "enc/sharp_edge_rd.h"
#include "enc/spline_fit.h"
#include "format/value_snaps.h"
#include "enc/vertex_relocation.h"
#include "format/wedges.h"

namespace gtri {

std::atomic<size_t> fit_cache_limit_for_tests{0};

namespace {

// With neither a rate, a quality nor a vertex count asked for: this rate
// for the pixels, at least kMinDefaultBytes, and the metadata on top, so a
// small or thin image is not left a handful of bytes (default_budget).
constexpr double kDefaultBpp = 0.16;
constexpr size_t kMinDefaultBytes = 512;
// Below this rate `auto` also tries the geodesic mesh at alpha 1.5.
constexpr double kLowRateBpp = 0.075;
constexpr uint64_t kMaxEncodePixels = uint64_t(1) << 26;
// Below this rate (under a rate) `auto` also tries its adaptive meshes and
// one geodesic mesh on the vertex lattice of every other pixel
// (position_grid.h).
constexpr double kLatticeBpp = 0.15;
// Above this many pixels (2048 x 2048) memory rules: `auto` runs its
// candidates one at a time and the rate search keeps few fits.
constexpr int64_t kLargeImagePixels = int64_t(1) << 22;
// Above this many pixels (724 x 724) the effort chosen by size is 2: at
// 1024² (camera, phantom, pic5 and aloe_depth upscaled, 0.05 and 0.1 bpp)
// it reached effort 3's PSNR on 6 of 8 points, +0.27 and -0.07 dB on the
// others, in 46 % of the time; at 2048² camera 38.98 dB both, 133 s against
// about 250 (bench/notes.md, session 22). The whole corpus is below it.
constexpr int64_t kFullSearchPixels = int64_t(1) << 19;
// Above this many pixels (2896 x 2896) the fastest effort draws its seeds on
// a quarter-resolution grid: at 4096² 57 s instead of 81 s and +0.33 dB on
// camera upscaled; at 1600² it cost a geometric image (phantom upscaled)
// 1.1 dB, so smaller images keep the half grid.
constexpr int64_t kHugeImagePixels = int64_t(1) << 23;
// `auto` fills the budget again with line edges on its best two candidates
// of the search (bench/notes.md, session 17).
constexpr size_t kLineCandidates = 2;
// At most this many corner points seed a geodesic candidate.
constexpr int kMaxCornerSeeds = 400;
// At most this many frequent values per channel are offered for snaps.
constexpr size_t kFrequentValues = 64;
// Vertex relocation (vertex_relocation.h) of every fit but the samples'
// plain one: cycles of relocation and refit (the adaptive mesh's flips
// again each time), passes per cycle, one-pixel moves per vertex and pass,
// and the least relative gain of a move. The adaptive mesh's vertices sit
// on its worst errors and on steps, where a small gain moves a vertex off a
// region it fitted exactly and its value then costs more than the error
// saved (phantom 0.2 bpp: 41.1 dB taking gains of 0.1, 46.5 of 0.2). On 21
// probe points of the geometric images +27.4 dB summed with one cycle,
// +39.7 with two (every point up), for about 1.8 and 2.2 times the time
// (bench/notes.md, session 15). `gtri:mesh geodesic` keeps the paper's
// mesh; auto's geodesic candidates relocate. None above kHugeImagePixels:
// the relocation is serial, and even one cycle of one pass took the fastest
// effort past a minute at 4096² through oiiotool (61.8 s, +0.66 dB).
constexpr int kRelocationCycles = 2;
constexpr int kRelocationPasses = 2;
constexpr int kRelocationSteps = 3;
constexpr double kAdaptiveRelocationGain = 0.2;
constexpr double kGeodesicRelocationGain = 0.0;

// The rate search's first luma step index: where most searches end.
constexpr int kFirstStepIndex = 176;
// The fill of the budget (Encoder::fill_budget, final_fill_guess): the
// secant's aim below the budget at efforts 1 and 3, as a fraction of the
// payload, and the fastest effort's first count with full fits, as a
// fraction of the count found on the samples' meshes.
constexpr double kSecantMargin = 0.002;
constexpr double kFastFinalFillGuess = 0.89;
// The default rate of an image of `pixels` pixels (kDefaultBpp, or the
// rate of kMinDefaultBytes where that is more).
double default_bpp(int64_t pixels) { return std::max(kDefaultBpp, double(kMinDefaultBytes) * 8.0 / double(pixels)); }
// A step index fine enough that 4 vertices reproduce a constant or planar
// image exactly (step 2^-14, far below the 16-bit quantum): tried first
// under a quality, whose search would otherwise settle on a coarser step
// inside its PSNR window.
constexpr uint8_t kExactStepIndex = 32;
// Quality -> luma step index when the vertex count is fixed by the caller.
uint8_t step_index_for_quality(int q) { return uint8_t(std::lround(200.0 - (q - 1) * 136.0 / 99.0)); }

struct Fit {
    TriMesh dt;        // Delaunay triangulation of the vertices (decoder's start)
    TriMesh mesh;      // the coded mesh
    FlipRounds flip_rounds;  // dt -> mesh
    size_t flips = 0;
    std::vector<std::vector<double>> coefficients;  // [channel][unknown]
    Eigen::SparseMatrix<double> gram;  // the fit's Gram matrix (quantizer.h)
    VertexGraph graph;                 // the coefficient coder's neighbours
    int position_prior = 0;            // of dt.vertices (position_coder.h)
    std::vector<uint8_t> sharp;  // per interior edge of `mesh`; empty: none (version 1)
    // The sharp edges that pay at a step index (sharp_edge_rd.h), for the
    // index tried last (a size trial and its measurement come in pairs).
    uint8_t pruned_step = 0;
    std::shared_ptr<const SharpSpline> pruned;
    std::shared_ptr<const PayloadHead> head;  // the payload's positions and flips, once coded
    bool fallback = false;  // the meshing fell back (see meshing.h)
    int repairs = 0;
};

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

// Mean squared error (unit range) below which a reconstruction counts as
// exact: PSNR 90 dB, far below the 16-bit quantum.
constexpr double kExactMse = 1e-9;

struct Trial {
    std::vector<uint8_t> file;
    double sse = 0;
    int vertices = 0;  // in the file
    int samples = 0;   // sample count the trial was run with
    uint8_t q = 0;
    int kind = 0;      // Encoder::Kind of the trial mesh
    PayloadBits bits;
    std::vector<Edge> lines;  // the line edges (for the stats)
    // No mesh or fit here: the searches keep many trials, and at large sizes
    // each fit is tens of MB. Encoder::fit_for(samples, kind) gives it back.
};

// The adaptive mesh's geodesic seeds do not depend on the sharp edges, and
// farthest point sampling is greedy, so fewer seeds are a prefix of more:
// the adaptive candidates of `auto` (with and without sharp edges, two seed
// densities) draw once, as many as the densest needs (the first to ask;
// the others wait or find them ready), and take prefixes.
class SeedCache {
public:
    explicit SeedCache(int densest_divisor) : densest_divisor_(densest_divisor) {}
    int densest_divisor() const { return densest_divisor_; }
    std::vector<int32_t> get(int count, int draw_count, const std::function<std::vector<int32_t>(int)>& draw) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (drawn_ < count) {
            drawn_ = std::max(count, draw_count);
            seeds_ = draw(drawn_);
        }
        return std::vector<int32_t>(seeds_.begin(), seeds_.begin() + std::min<ptrdiff_t>(count, ptrdiff_t(seeds_.size())));
    }

private:
    std::mutex mutex_;
    const int densest_divisor_;
    int drawn_ = 0;  // the count drawn (seeds_ may hold fewer: every pixel a seed)
    std::vector<int32_t> seeds_;
};

// The image as the encoder codes it: its layout, coded planes and their row
// prefix sums. Made once and shared by `auto`'s candidates (the prefix sums
// are 24 bytes a pixel and channel: 100 MB for a grey 2048² image).
struct CodedImage {
    PlaneLayout layout;
    std::vector<float> coded;
    std::vector<const float*> planes;
    std::unique_ptr<PlaneMoments> moments;
    // Per coded channel, its most frequent exact values (value_snaps.h).
    std::vector<std::vector<FrequentValue>> frequent;
    explicit CodedImage(const EncodeInput& in, bool snaps) {
        const Image& img = *in.image;
        layout = plan_layout(img.width, img.height, img.channels, in.alpha_channel);
        coded = to_coded_planes(img, layout);
        const size_t gn = size_t(layout.grid_w) * size_t(layout.grid_h);
        for (int c = 0; c < layout.channels; ++c) planes.push_back(coded.data() + size_t(c) * gn);
        moments = std::make_unique<PlaneMoments>(planes, layout.grid_w, layout.grid_h);
        // A flat colour worth a snap covers a few hundred pixels of a
        // 512² image at least; more than kFrequentValues of them are noise.
        if (snaps)
            for (const float* plane : planes)
                frequent.push_back(frequent_values(plane, layout.grid_w, layout.grid_h, std::max<size_t>(16, gn / 4096),
                                                   kFrequentValues));
    }
};

class Encoder {
public:
    // seed_divisor: the adaptive mesh starts from count / seed_divisor
    // geodesic farthest points. inner_threads: threads for the per-triangle
    // work (rasterised sums, local fits) of this encoder, when it is the only
    // one running; the file is the same for any count.
    Encoder(const EncodeInput& in, const EncodeParams& p, SeedCache* seeds = nullptr, int seed_divisor = 16,
            int inner_threads = 1, bool corner_seeds = false, bool relocate_geodesic = false,
            std::shared_ptr<const CodedImage> image = nullptr)
        : in_(in), params_(p), image_(image ? std::move(image) : std::make_shared<const CodedImage>(in, p.snaps)),
          L_(image_->layout), planes_(image_->planes), moments_(image_->moments.get()), seed_cache_(seeds),
          seed_divisor_(seed_divisor),
          inner_threads_(std::max(1, inner_threads)), corner_seeds_(corner_seeds),
          position_shift_(std::clamp(p.position_shift, 0, kMaxPositionShift)),
          relocation_gain_(p.mesh == MeshMode::Adaptive ? kAdaptiveRelocationGain
                           : relocate_geodesic         ? kGeodesicRelocationGain
                                                       : -1.0) {
        const Image& img = *in.image;
        header_.width = uint32_t(img.width);
        header_.height = uint32_t(img.height);
        header_.channels = uint8_t(img.channels);
        header_.pixel_type = in.pixel_type;
        header_.flags = 0;
        if (L_.alpha >= 0) header_.flags |= kFlagAlpha;
        if (L_.ycocg) header_.flags |= kFlagYCoCg;
        names_ = in.channel_names;
        if (!names_.empty() && names_ != standard_channel_names(img.channels)) header_.flags |= kFlagCustomNames;
        std::vector<uint8_t> empty;
        write_container(header_, names_, in_.metadata, {}, empty);
        fixed_bytes_ = empty.size();
    }

    // Farthest point meshing samples, corners first, up to `count`.
    void sample(int count) {
        requested_samples_ = count;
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
            const int seed_count = seeds_for(seed_divisor_);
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
                seed_cache_ ? seed_cache_->get(seed_count, seeds_for(seed_cache_->densest_divisor()), draw)
                            : draw(seed_count);
            samples_ = error_driven_sampling(*moments_, seeds, count, params_.edges ? params_.edge_threshold : 0.0,
                                             inner_threads_, position_shift_);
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
            if (corner_seeds_) initial = corner_points(planes_, L_.grid_w, L_.grid_h, std::min(count / 4, kMaxCornerSeeds));
            mesher_ = make_mesher(position_shift_);
            mesher_->sample(count, initial);
            samples_ = mesher_->samples();
        }
    }
    // The fastest effort's seed grid: half resolution; a quarter above
    // kHugeImagePixels, where the seeds' fast marching was a quarter of the
    // encode (bench/notes.md, session 13).
    int seed_grid_factor() const { return int64_t(L_.grid_w) * L_.grid_h > kHugeImagePixels ? 4 : 2; }
    int max_vertices() const { return int(samples_.size()); }
    int relocation_cycles() const {
        return int64_t(L_.grid_w) * L_.grid_h > kHugeImagePixels ? 0 : kRelocationCycles;
    }
    // The meshing proper (geodesic dual) only applies to farthest point samples.
    bool geodesic_meshing() const { return params_.mesh != MeshMode::Adaptive; }

    // Kinds of trial mesh: the Delaunay triangulation of the first m samples
    // (cheap, for the rate search), the geodesic mesh of the first m samples
    // (with repairs), the geodesic mesh with exactly m vertices, or the
    // samples' Delaunay triangulation without the adaptive mesh's
    // data-dependent flips (cheaper still: the fastest effort's step search).
    enum class Kind { SamplesDelaunay = 0, Geodesic = 1, GeodesicExact = 2, SamplesPlain = 3 };
    static bool samples_kind(Kind k) { return k == Kind::SamplesDelaunay || k == Kind::SamplesPlain; }

    std::shared_ptr<Fit> fit_for(int m, Kind kind) {
        const int64_t key = int64_t(m) * 4 + int64_t(kind);
        auto it = fits_.find(key);
        if (it != fits_.end()) {
            fit_used_[key] = ++use_clock_;
            return it->second;
        }
        auto f = std::make_shared<Fit>();
        TriMesh target;
        if (samples_kind(kind)) {
            std::vector<Point> pts;
            const auto& S = samples_;
            for (int i = 0; i < m; ++i) pts.push_back({S[size_t(i)] % L_.grid_w, S[size_t(i)] / L_.grid_w});
            target.vertices = pts;
        } else {
            MeshingResult r = kind == Kind::GeodesicExact ? mesher_->mesh_exact(m) : mesher_->mesh(m);
            target = std::move(r.mesh);
            f->fallback = r.fallback;
            f->repairs = r.repairs;
        }
        std::vector<Point> pts = target.vertices;
        sort_canonical(pts);
        if (pts.size() != target.vertices.size() || !delaunay_triangulate(pts, f->dt)) return nullptr;
        f->mesh = f->dt;
        if (!samples_kind(kind) && params_.mesh == MeshMode::Geodesic) {
            // Connectivity: rounds of flips from the Delaunay triangulation
            // towards the geodesic mesh; the mesh they reach is the one coded.
            TriMesh g = to_canonical_order(target);
            f->flips = plan_flip_rounds(f->mesh, g, f->flip_rounds, flip_visit_for_version(kVersion));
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
        // Moves m's vertices (relocate_vertices); on a move, f->dt becomes
        // the Delaunay triangulation of the new positions and m is put on
        // their canonical order (its coefficients are stale then).
        // With sharp edges the stars are judged on the spline with the
        // jumps choose_sharp_edges proposes for m: a vertex then moves onto
        // the step its sharp edges are to follow, where the smooth spline
        // would have it straddle the step (0.05 bpp, effort 3: aloe_depth
        // +0.95 dB, pic5 +3.85, phantom +2.45; bench/notes.md, session 20).
        auto relocate = [&](TriMesh& m) {
            if (relocation_gain_ < 0) return 0;
            std::vector<uint8_t> sharp;
            if (params_.edges) sharp = choose_sharp_edges(m, *moments_, params_.edge_threshold, inner_threads_);
            size_t moved;
            if (std::any_of(sharp.begin(), sharp.end(), [](uint8_t b) { return b != 0; })) {
                const Wedges w = build_wedges(m, sharp);
                std::vector<std::vector<double>> coef;
                if (!fit_spline(m, w, spline_sums(m, *moments_, inner_threads_), L_.grid_w, L_.grid_h, planes_, coef))
                    return -1;
                moved = relocate_vertices(m, *moments_, coef, kRelocationPasses, kRelocationSteps, relocation_gain_,
                                          position_shift_, &w);
            } else {
                moved = relocate_vertices(m, *moments_, f->coefficients, kRelocationPasses, kRelocationSteps,
                                          relocation_gain_, position_shift_);
            }
            if (moved == 0) return 0;
            m = to_canonical_order(m);
            std::vector<Point> pts = m.vertices;
            return delaunay_triangulate(pts, f->dt) ? 1 : -1;
        };
        if (params_.mesh == MeshMode::Adaptive && kind != Kind::SamplesPlain) {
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
                f->flips = plan_flip_rounds(f->mesh, target, f->flip_rounds, flip_visit_for_version(kVersion));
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
                f->flips = plan_flip_rounds(f->mesh, target, f->flip_rounds, flip_visit_for_version(kVersion));
                sums = spline_sums(f->mesh, *moments_, inner_threads_);
                if (!fit_spline(f->mesh, build_wedges(f->mesh, {}), sums, L_.grid_w, L_.grid_h, planes_,
                                f->coefficients, &f->gram))
                    return nullptr;
            }
        }
        if (params_.edges) {
            // The proposed sharp edges; run() keeps those that pay at its step.
            std::vector<uint8_t> sharp =
                choose_sharp_edges(f->mesh, *moments_, params_.edge_threshold, inner_threads_);
            if (std::any_of(sharp.begin(), sharp.end(), [](uint8_t b) { return b != 0; })) {
                std::vector<std::vector<double>> coef;
                if (!fit_spline(f->mesh, build_wedges(f->mesh, sharp), sums, L_.grid_w, L_.grid_h, planes_, coef, &f->gram))
                    return nullptr;
                f->sharp = std::move(sharp);
                f->coefficients = std::move(coef);
            }
        }
        f->graph = unknown_graph(build_wedges(f->mesh, f->sharp));
        f->position_prior = choose_position_prior(f->dt.vertices, L_.grid_w, L_.grid_h, position_shift_);
        fits_[key] = f;
        fit_used_[key] = ++use_clock_;
        if (samples_kind(kind)) evict_samples_fits(key);
        return f;
    }

    // At large sizes the samples' fits of the rate search were the peak
    // (about 40 MB each at 2^24 pixels, 15 of them): only the most recently
    // used few stay. A fit asked for again is rebuilt, the same (it depends
    // on the samples and the image only), with its trials.
    void evict_samples_fits(int64_t just_made) {
        const size_t limit = fits_kept_limit();
        if (limit == 0) return;
        for (;;) {
            size_t n = 0;
            int64_t oldest = -1;
            for (const auto& [key, f] : fits_) {
                if (!samples_kind(Kind(key % 4))) continue;
                ++n;
                if (key != just_made && (oldest < 0 || fit_used_[key] < fit_used_[oldest])) oldest = key;
            }
            if (n <= limit || oldest < 0) return;
            fits_.erase(oldest);
            fit_used_.erase(oldest);
            const int count = int(oldest / 4);
            for (auto it = runs_.begin(); it != runs_.end();)
                it = std::get<0>(it->first) == count && std::get<1>(it->first) % 4 == int(oldest % 4) ? runs_.erase(it)
                                                                                                            : ++it;
        }
    }
    // Every cached fit and trial (the samples changed, or the edges setting).
    void drop_fits() {
        fits_.clear();
        fit_used_.clear();
        runs_.clear();
    }
    size_t fits_kept_limit() const {
        const size_t forced = fit_cache_limit_for_tests.load();
        if (forced > 0) return forced;
        return int64_t(L_.grid_w) * L_.grid_h > kLargeImagePixels ? 4 : 0;
    }

    // Lagrange multiplier of the quantiser (quantizer.h) at step `step`:
    // kRdoqSlope step^2 times the mean weight of a coefficient (Phi's
    // diagonal: the pixels its hat function covers), per channel weight.
    // 0.2 measured best of 0 / 0.1 / 0.2 / 0.4 (bench/notes.md).
    static constexpr double kRdoqSlope = 0.2;
    // How much a coded channel's squared error weighs in the image's: the
    // inverse YCoCg transform sums Y three times, Co twice, Cg three times.
    double channel_weight(int c) const {
        if (!L_.ycocg || c > 2) return 1.0;
        return c == 1 ? 2.0 : 3.0;
    }

    // The sharp edges of fit f that pay at step index qy (sharp_edge_rd.h),
    // priced like the quantiser's bits; a flag taken as 2 bits saved.
    static constexpr double kSharpFlagBits = 2.0;
    std::shared_ptr<const SharpSpline> sharp_spline(Fit& f, uint8_t qy) {
        if (f.pruned && f.pruned_step == qy) return f.pruned;
        const std::vector<uint8_t> idx = step_indices(qy);
        const double mean_weight = f.gram.rows() > 0 ? f.gram.diagonal().mean() : 0.0;
        SharpEdgePrice price;
        for (int c = 0; c < L_.channels; ++c) {
            const double step = step_from_index(idx[size_t(c)]);
            price.step.push_back(step);
            price.lambda.push_back(kRdoqSlope * step * step * mean_weight / channel_weight(c));
            price.weight.push_back(channel_weight(c));
        }
        price.flag_cost = kSharpFlagBits * price.lambda[0] * price.weight[0];
        auto s = std::make_shared<SharpSpline>();
        if (!prune_sharp_edges(f.mesh, f.sharp, f.coefficients, f.gram, price, *s)) return nullptr;
        f.pruned = s;
        f.pruned_step = qy;
        return s;
    }

    // The line edges of trial payload p (line_edges.h), priced like the
    // quantiser's bits: on the decoder's planes without lines, every interior
    // edge whose line removes more error than its bits cost. The bits a line
    // costs depend on how many there are (the flags' and values' models
    // learn), so the estimate is corrected once from the coded size, and the
    // set is kept only if its coded bits pay for it (else no line at all).
    static constexpr double kLineFlagBits = 3.0, kLineValueBits = 3.0;
    // The quantiser's price of a bit overprices a line's: filling the
    // budget again at each of these multiples of it and keeping the best
    // (pic5 0.2 bpp: 1.0 left 29.59 dB unchanged, 0.5 29.95, 0.25 30.22).
    static constexpr double kLinePriceScale[] = {0.5, 0.25};
    static constexpr double kLineRateFloor = 0.96;
    bool lines_wanted() const { return params_.lines; }
    bool choose_lines(const Fit& f, double mean_weight, const VertexGraph& graph, Payload& p, Trial& t) const {
        const std::vector<float> rendered = render_payload(f.mesh, p, nullptr, inner_threads_);
        LinePrice price;
        for (int c = 0; c < L_.channels; ++c) {
            price.step.push_back(step_from_index(p.step_index[size_t(c)]));
            price.weight.push_back(channel_weight(c));
        }
        price.bit_price = kLinePriceScale[lines_level_ - 1] * kRdoqSlope * price.step[0] * price.step[0] * mean_weight *
                          channel_weight(0);
        price.snaps = p.snaps;
        price.flag_bits = kLineFlagBits;
        price.value_bits = kLineValueBits;
        const std::vector<Edge> edges = interior_edges(f.mesh);
        // The tail's size with lines c (in p for the write: no copy of the values).
        auto coded_bits = [&](LineChoice& c, size_t& bits) {
            std::swap(p.line, c.line);
            std::swap(p.line_values, c.values);
            std::vector<uint8_t> out;
            const bool ok = write_payload_tail(p, kVersion, f.mesh, *f.head, out, nullptr, &graph);
            std::swap(p.line, c.line);
            std::swap(p.line_values, c.values);
            bits = out.size() * 8;
            return ok;
        };
        size_t none_bits = 0;
        LineChoice best;  // none
        double best_cost = 0;  // error change + price of the bits, against no line
        if (!coded_bits(best, none_bits)) return false;
        for (int round = 0; round < 2; ++round) {
            LineChoice c =
                choose_line_edges(f.mesh, edges, planes_, rendered.data(), L_.grid_w, L_.grid_h, price);
            if (c.lines == 0) break;
            size_t bits = 0;
            if (!coded_bits(c, bits)) return false;
            const double extra = double(bits) - double(none_bits);
            const double cost = -c.gain + price.bit_price * extra;
            // Next round: the value bits a line really took.
            price.value_bits = std::max(0.0, (extra / double(c.lines) - price.flag_bits) / double(L_.channels));
            if (cost < best_cost) {
                best_cost = cost;
                best = std::move(c);
            }
        }
        for (size_t i = 0; i < best.line.size(); ++i)
            if (best.line[i]) t.lines.push_back(edges[i]);
        p.line = std::move(best.line);
        p.line_values = std::move(best.values);
        return true;
    }

    std::vector<uint8_t> step_indices(uint8_t qy) const {
        std::vector<uint8_t> s(size_t(L_.channels), qy);
        // Chroma a quarter octave coarser: +4 rather than session 4's +16
        // gained +3.45 dB summed over 24 colour probe points, 22 of them up
        // (bench/notes.md, session 10); +0 and +8 gained less.
        if (L_.ycocg) s[1] = s[2] = uint8_t(std::min(255, qy + 4));
        return s;
    }

    // One trial: the file of the first m samples' mesh of `kind` at step
    // index qy, and (measure) its squared error as read back. Trials are
    // memoised: the searches come back to the same (count, step) often, and
    // a measurement usually follows the size trial it picks.
    bool run(int m, uint8_t qy, bool measure, Trial& t, Kind kind) {
        // (Trials with line edges are memoised apart: kind + 4 per level;
        // those with free snaps: + 16.)
        const auto key = std::make_tuple(m, int(kind) + 4 * lines_level_ + (free_snaps_ ? 16 : 0), int(qy));
        auto it = runs_.find(key);
        if (it == runs_.end()) {
            RunMemo r;
            if (!code_trial(m, qy, r.trial, r.payload, r.fit, kind)) return false;
            it = runs_.emplace(key, std::move(r)).first;
        }
        RunMemo& r = it->second;
        if (measure && !r.measured) {
            r.trial.sse = squared_error(render_payload(r.fit->mesh, r.payload, nullptr, inner_threads_), L_, *in_.image,
                                        in_.pixel_type);
            r.measured = true;
            r.payload = Payload();
            r.fit.reset();
        }
        t = r.trial;
        return true;
    }

    // Codes one trial; `f` receives its fit (for a measurement).
    bool code_trial(int m, uint8_t qy, Trial& t, Payload& p, std::shared_ptr<Fit>& f, Kind kind) {
        f = fit_for(m, kind);
        if (!f) return false;
        p.grid_w = L_.grid_w;
        p.grid_h = L_.grid_h;
        p.vertices = f->dt.vertices;
        p.position_prior = f->position_prior;
        p.position_shift = position_shift_;
        p.flip_rounds = f->flip_rounds;
        p.flip_count = f->flips;
        p.boundary_vertices = uint32_t(f->mesh.boundary_vertex_count());
        t.vertices = int(p.vertices.size());
        t.samples = m;
        p.step_index = step_indices(qy);
        const std::vector<std::vector<double>>* coefficients = &f->coefficients;
        const Eigen::SparseMatrix<double>* gram = &f->gram;
        const VertexGraph* graph = &f->graph;
        std::shared_ptr<const SharpSpline> spline;
        if (!f->sharp.empty()) {
            spline = sharp_spline(*f, qy);
            if (!spline) return false;
            coefficients = &spline->coefficients;
            gram = &spline->gram;
            graph = &spline->graph;
            p.sharp = spline->sharp;
        }
        p.values.resize(size_t(L_.channels));
        const double mean_weight = gram->rows() > 0 ? gram->diagonal().mean() : 0.0;
        p.snaps.clear();
        std::vector<double> diagonal;
        if (!image_->frequent.empty()) {
            p.snaps.resize(size_t(L_.channels));
            const Eigen::VectorXd d = gram->diagonal();
            diagonal.assign(d.data(), d.data() + d.size());
        }
        for (int c = 0; c < L_.channels; ++c) {
            const double step = step_from_index(p.step_index[size_t(c)]);
            const double lambda = kRdoqSlope * step * step * mean_weight / channel_weight(c);
            const Snaps* snaps = nullptr;
            if (!p.snaps.empty()) {
                // (Phi's diagonal weighs each value by its pixels, as lambda's bits.)
                p.snaps[size_t(c)] = choose_snaps(image_->frequent[size_t(c)], step, (*coefficients)[size_t(c)],
                                                  diagonal, free_snaps_ ? 0.0 : lambda);
                snaps = &p.snaps[size_t(c)];
            }
            p.values[size_t(c)] = quantize_coefficients(*gram, *graph, (*coefficients)[size_t(c)], step, lambda, snaps);
        }
        if (std::all_of(p.snaps.begin(), p.snaps.end(), [](const Snaps& s) { return s.empty(); })) p.snaps.clear();
        std::vector<uint8_t> payload;
        const int version = kVersion;
        if (!f->head) {
            // Positions and flips: coded once per mesh. (The flips turn the
            // Delaunay triangulation into f->mesh, the mesh the tail codes on.)
            auto head = std::make_shared<PayloadHead>();
            TriMesh work = f->dt;
            if (!write_payload_head(p, version, work, *head)) return false;
            f->head = std::move(head);
        }
        t.lines.clear();
        if (lines_level_ > 0 && !choose_lines(*f, mean_weight, *graph, p, t))
            return false;
        if (!write_payload_tail(p, version, f->mesh, *f->head, payload, &t.bits, graph)) return false;
        t.file.clear();
        Header h = header_;
        h.version = uint8_t(version);
        write_container(h, names_, in_.metadata, payload, t.file);
        t.q = qy;
        t.kind = int(kind);
        // What a measurement needs (the render): the values, not the geometry.
        p.vertices.clear();
        p.flip_rounds = FlipRounds();
        return true;
    }

    // Sample counts the step search may use: 4, then about 3 % apart. A fit
    // depends on the count but not on the step, so steps searched on a
    // common grid of counts share their fits.
    static int grid_next(int m) { return std::max(m + 1, int(double(m) * 1.03)); }
    static int grid_floor(int m) {
        int g = 4;
        while (grid_next(g) <= m) g = grid_next(g);
        return std::min(g, m);
    }

    // Hill-climb on the step index from q (updated) and its trial `cur`:
    // moves by each stride in turn while a neighbour's trial is better.
    // eval(q) is the trial of step q (nullptr: none); stop() ends the climb.
    template <class Eval, class Better, class Stop>
    static const Trial* climb_steps(int& q, const Trial* cur, const std::vector<int>& strides, Eval&& eval,
                                    Better&& better, Stop&& stop) {
        for (int stride : strides) {
            for (bool moved = true; moved;) {
                moved = false;
                for (int d : {-stride, stride}) {
                    const Trial* t = eval(q + d);
                    if (stop()) return cur;
                    if (t && better(t, cur)) {
                        cur = t;
                        q = std::clamp(q + d, 0, 255);
                        moved = true;
                        break;
                    }
                }
            }
        }
        return cur;
    }

    // The largest sample count whose file fits `budget` bytes at step qy,
    // starting the search at `guess` (on_grid: the largest such count of
    // the grid above). File size grows nearly linearly with the count, so a
    // secant step lands close in two or three trials; a bisection of the
    // bracket takes over when it does not.
    bool fill_budget(size_t budget, uint8_t qy, Trial& best, Kind kind, int guess, bool on_grid = false) {
        const double overhead = double(fixed_bytes_) + 16.0;
        const int top = on_grid ? grid_floor(max_vertices()) : max_vertices();
        auto snap = [&](int m) { return on_grid ? grid_floor(std::clamp(m, 4, top)) : std::clamp(m, 4, top); };
        int lo = 0, hi = top + 1;  // largest known to fit, smallest known not to
        Trial t;
        int m = snap(guess);
        int prev_m = -1;  // the trial before m, for the secant
        double prev_size = 0;
        for (int iter = 0; iter < 16; ++iter) {
            if (!run(m, qy, false, t, kind)) return false;
            const double size = double(t.file.size());
            if (t.file.size() <= budget) {
                lo = std::max(lo, m);
                if (size >= 0.985 * double(budget) || m == top) break;
            } else {
                hi = std::min(hi, m);
            }
            // A geodesic mesh is not shared by other steps' searches: only
            // the best so far stays (at large sizes each is tens of MB).
            if (kind == Kind::Geodesic) forget(kind, lo);
            // Close enough to a count known not to fit (top + 1 is not known:
            // the samples ran out, so top itself is the one to try).
            if (on_grid ? lo > 0 && grid_next(lo) >= hi : hi <= top && hi - lo <= std::max(1, lo / 128)) break;
            double next_count = std::floor(double(m) * (double(budget) - overhead) / std::max(1.0, size - overhead) * 0.995);
            // Efforts 1 and 3, from the second trial on: the line through
            // the last two, aimed at 99.8 % of the budget. The size is not
            // proportional to the count (camera 4096², 0.1 bpp: +23 % count,
            // +19 % bytes), so the proportional step crept up from below.
            // Effort 1's probe set: 24 % less time, +1.23 dB summed over 48
            // points; effort 3 on the same 48: 9 % less time, +0.64 dB
            // summed. Not at effort 2: camera 2048² took 27 % longer with it
            // (bench/notes.md, sessions 23 and 24).
            if (params_.effort != 2 && prev_m > 0 && prev_m != m) {
                const double slope = (size - prev_size) / double(m - prev_m);
                const double target = double(budget) - kSecantMargin * (double(budget) - overhead);
                if (slope > 0) next_count = std::floor(double(m) + (target - size) / slope);
            }
            prev_m = m;
            prev_size = size;
            // (Clamped before the conversion: a nearly flat line aims far.)
            int next = int(std::clamp(next_count, 0.0, double(top) + 1.0));
            if (next <= lo || next >= hi) next = lo > 0 ? lo + (hi - lo) / 2 : std::max(4, hi / 2);
            next = snap(next);
            if (on_grid && next <= lo && lo > 0) next = grid_next(lo);
            if (next == m || next >= hi) break;
            m = next;
        }
        if (lo < 4) {
            // The search ran out without a fitting count: the smallest one.
            if (!run(4, qy, false, t, kind) || t.file.size() > budget) return false;
            lo = 4;
        }
        return run(lo, qy, true, best, kind);
    }

    Status encode_to_budget(size_t budget, Trial& best) {
        // Hill-climb on the step index; each step's vertex count fills the budget.
        std::map<int, Trial> tried;
        int guess = int(double(budget) * 8.0 / 12.0);
        // The fastest effort climbs on fits without the data-dependent flips
        // (a third of a fit's cost), then fills the budget at the step found
        // with the full fits: 4096² 57 -> 46 s, probe set -0.03 dB a point
        // (bench/notes.md, session 13).
        const Kind climb_kind =
            params_.mesh == MeshMode::Adaptive && params_.effort <= 1 ? Kind::SamplesPlain : Kind::SamplesDelaunay;
        auto eval = [&](int q) -> const Trial* {
            q = std::clamp(q, 0, 255);
            auto it = tried.find(q);
            if (it != tried.end()) return it->second.file.empty() ? nullptr : &it->second;
            Trial t;
            if (!fill_budget(budget, uint8_t(q), t, climb_kind, guess, true)) t.file.clear();
            else guess = t.samples;
            auto& slot = tried[q] = std::move(t);
            return slot.file.empty() ? nullptr : &slot;
        };
        int q = kFirstStepIndex;
        const Trial* cur = eval(q);
        while (!cur && q < 255) cur = eval(q = std::min(255, q + 16));
        if (!cur) {
            Trial smallest;
            size_t min_bytes = run(4, 255, false, smallest, Kind::SamplesDelaunay) ? smallest.file.size() : 0;
            std::vector<uint8_t> meta;
            write_metadata(in_.metadata, meta);
            return Status::failure("gtri: the requested rate (" + std::to_string(budget) +
                                   " bytes) is below the smallest file this image can have (" +
                                   std::to_string(min_bytes) + " bytes, " + std::to_string(meta.size()) +
                                   " of them metadata)");
        }
        cur = climb_steps(q, cur, {16, 8, 4}, eval, [](const Trial* a, const Trial* b) { return a->sse < b->sse; },
                          [] { return false; });
        best = *cur;
        tried.clear();
        if (climb_kind == Kind::SamplesPlain) forget(Kind::SamplesPlain);
        // The geodesic meshes come next: the samples' meshes and their trials
        // go first (with the geodesic engine alive, they were the peak).
        if (geodesic_meshing()) forget(Kind::SamplesDelaunay);
        {
            // The search ran on the samples' Delaunay meshes (cheap) and on
            // the grid of counts. Now the meshing proper at the chosen step
            // (repairs and flips cost bits, so the sample count can only come
            // down), or the samples' mesh with the count filled off the grid.
            Trial g;
            if (geodesic_meshing() && fill_budget(budget, best.q, g, Kind::Geodesic, best.samples)) {
                best = std::move(g);
            } else if (fill_budget(budget, best.q, g, Kind::SamplesDelaunay, final_fill_guess(best.samples, climb_kind)) &&
                       (g.sse <= best.sse || climb_kind == Kind::SamplesPlain)) {
                best = std::move(g);
            }
        }
        shrink_if_exact(best);
        return Status::success();
    }

    // Where the fill with the samples' full fits starts from the count the
    // step search found. After a search on the plain fits (the adaptive
    // mesh at the fastest effort) the flips and the moved vertices cost
    // bits, so 11 % lower (camera 512², 0.1 bpp: 2233 samples, 1966
    // vertices), saving one full fit of three; otherwise the search's own
    // trial, already made.
    static int final_fill_guess(int samples, Kind climb_kind) {
        return climb_kind == Kind::SamplesPlain ? int(double(samples) * kFastFinalFillGuess) : samples;
    }

    // Drops the cached fits and trials of one kind, but those of count
    // `keep` (they are rebuilt, the same, if asked for again).
    void forget(Kind kind, int keep = -1) {
        for (auto it = fits_.begin(); it != fits_.end();) {
            if (it->first % 4 == int64_t(kind) && it->first / 4 != keep) {
                fit_used_.erase(it->first);
                it = fits_.erase(it);
            } else {
                ++it;
            }
        }
        for (auto it = runs_.begin(); it != runs_.end();)
            it = std::get<1>(it->first) % 4 == int(kind) && std::get<0>(it->first) != keep ? runs_.erase(it) : ++it;
    }

    // Filling the budget is right while vertices buy accuracy. When the
    // reconstruction is already near exact (constant or planar images, PSNR
    // 50 dB and up), the smallest count that is as good is the better file.
    // The small meshes take every snap that lowers their error: a flat
    // colour the full budget's many values reached through snaps, a few
    // values reach only through theirs, which the bit price would refuse.
    void shrink_if_exact(Trial& best) {
        const double n = double(L_.width) * L_.height * L_.channels;
        if (best.sse > 1e-5 * n) return;
        for (int m = 4; m < best.samples; m *= 4) {
            Trial t;
            free_snaps_ = !image_->frequent.empty();
            const bool ok = run(m, best.q, true, t, Kind::SamplesDelaunay);
            free_snaps_ = false;
            if (!ok) return;
            if (t.sse <= best.sse * 1.001 + kExactMse * n && t.file.size() < best.file.size()) {
                best = std::move(t);
                return;
            }
        }
    }

    // Quality: the smallest file whose decoded PSNR lies in [floor_db,
    // ceiling_db) (quality_psnr(Q) and quality_psnr(Q + 1)). The floor is
    // the quality asked for; the ceiling is what makes quality monotone in
    // Q whatever the search finds: every file of Q lies below every file of
    // Q + 1. The search: on the grid of counts, the smallest count that
    // reaches the floor at each step index, a hill-climb on the step for the
    // smallest file, the count refined off the grid (and the meshing proper),
    // then a coarser step if the file overshoots the ceiling.
    enum class QualityResult { Done, NeedSamples, Failed };
    QualityResult encode_to_quality(double floor_db, double ceiling_db, Trial& best) {
        const double n = double(L_.width) * L_.height * L_.channels;
        const double sse_max = n * std::pow(10.0, -floor_db / 10.0);
        const double sse_min = std::isfinite(ceiling_db) ? n * std::pow(10.0, -ceiling_db / 10.0) : -1.0;
        auto meets = [&](const Trial& t) { return t.sse <= sse_max; };
        const int top = max_vertices();
        const int lowest = std::min(4, top);
        {
            // A constant or planar image is exact with the fewest vertices
            // at any quality: nothing smaller or better is to be found.
            Trial t;
            if (!run(lowest, kExactStepIndex, true, t, Kind::SamplesDelaunay)) return QualityResult::Failed;
            if (t.sse <= kExactMse * n) {
                best = std::move(t);
                return QualityResult::Done;
            }
        }
        std::vector<int> grid;
        for (int g = lowest; g < top; g = grid_next(g)) grid.push_back(g);
        grid.push_back(top);

        // The smallest entry of `counts` whose trial at step qy meets the
        // floor (the error falls nearly monotonically with the count):
        // galloping from index `guess`, then bisection. false: none does
        // (or a trial failed: `error`).
        bool error = false;
        auto smallest = [&](const std::vector<int>& counts, uint8_t qy, Kind kind, long guess, Trial& out) {
            long fail = -1, meet = long(counts.size());  // largest known to fail, smallest known to meet
            auto test = [&](long i) {
                Trial t;
                if (!run(counts[size_t(i)], qy, true, t, kind)) {
                    error = true;
                    return false;
                }
                if (!meets(t)) {
                    fail = std::max(fail, i);
                    return false;
                }
                if (i < meet) {
                    meet = i;
                    out = std::move(t);
                }
                return true;
            };
            const long last = long(counts.size()) - 1;
            long i = std::clamp(guess, 0L, last);
            if (test(i)) {
                for (long stride = 1; i > 0 && !error;) {
                    const long j = std::max(0L, i - stride);
                    if (!test(j)) break;
                    i = j;
                    stride *= 2;
                }
            } else {
                for (long stride = 1; i < last && !error;) {
                    const long j = std::min(last, i + stride);
                    if (test(j)) break;
                    i = j;
                    stride *= 2;
                }
            }
            while (!error && meet <= last && meet - fail > 1) test(fail + (meet - fail) / 2);
            return !error && meet <= last;
        };

        // Step index whose quantisation noise (step^2 / 12) alone is the
        // floor's error: the search starts there and goes finer.
        const double mse = sse_max / n;
        const int q_start = std::clamp(int(std::lround(16.0 * (std::log2(std::sqrt(12.0 * mse)) + 16.0))) - 8, 0, 255);
        std::map<int, Trial> tried;
        long guess = long(grid.size()) / 2;
        auto eval = [&](int q) -> const Trial* {
            q = std::clamp(q, 0, 255);
            auto it = tried.find(q);
            if (it != tried.end()) return it->second.file.empty() ? nullptr : &it->second;
            Trial t;
            if (!smallest(grid, uint8_t(q), Kind::SamplesDelaunay, guess, t)) t.file.clear();
            else guess = long(std::lower_bound(grid.begin(), grid.end(), t.samples) - grid.begin());
            auto& slot = tried[q] = std::move(t);
            return slot.file.empty() ? nullptr : &slot;
        };
        auto better = [](const Trial* a, const Trial* b) {
            return a->file.size() < b->file.size() || (a->file.size() == b->file.size() && a->sse < b->sse);
        };
        {
            // Within reach? Every sample at a step whose noise is 1/16 of
            // the floor's error (finer steps buy nothing more).
            Trial t;
            if (!run(top, uint8_t(std::max(0, q_start - 32)), true, t, Kind::SamplesDelaunay))
                return QualityResult::Failed;
            if (!meets(t)) {
                best = std::move(t);
                return requested_samples_ > top || top >= int64_t(L_.grid_w) * L_.grid_h ? QualityResult::Done
                                                                                           : QualityResult::NeedSamples;
            }
        }
        int q = q_start;
        const Trial* cur = eval(q);
        while (!cur && !error && q > 0) cur = eval(q = std::max(0, q - 8));
        if (error || !cur) return QualityResult::Failed;
        cur = climb_steps(q, cur, {16, 8, 4}, eval, better, [&] { return error; });
        if (error) return QualityResult::Failed;
        if (cur->samples >= top && requested_samples_ == top && top < int64_t(L_.grid_w) * L_.grid_h)
            return QualityResult::NeedSamples;  // more samples may make a smaller file
        best = *cur;
        const uint8_t qy = best.q;
        {
            // Off the grid: the smallest count between the grid's previous
            // entry and the one found; or the meshing proper, on the grid.
            const auto at = std::lower_bound(grid.begin(), grid.end(), best.samples);
            const int from = at == grid.begin() ? lowest : *(at - 1) + 1;
            std::vector<int> counts;
            for (int m = from; m <= best.samples; ++m) counts.push_back(m);
            Trial t;
            if (!geodesic_meshing() && smallest(counts, qy, Kind::SamplesDelaunay, long(counts.size()) - 1, t) &&
                t.file.size() <= best.file.size())
                best = std::move(t);
            if (geodesic_meshing()) {
                // (On the grid: each count is a meshing of its own.)
                Trial g;
                const long at_best = long(std::lower_bound(grid.begin(), grid.end(), best.samples) - grid.begin());
                if (smallest(grid, qy, Kind::Geodesic, at_best, g)) best = std::move(g);
            }
            if (error) return QualityResult::Failed;
        }
        // Over the ceiling: coarser steps at the count found, each with the
        // few more vertices it may need to reach the floor again. A file that
        // is exact with the fewest vertices there are stays (a constant or
        // planar image is not made worse to sit under a ceiling).
        const bool exact_minimum = best.sse <= kExactMse * n && best.samples <= lowest;
        if (best.sse < sse_min && !exact_minimum) {
            const Kind kind = Kind(best.kind);
            const int m0 = best.samples;
            bool done = false;
            for (int d = 1; d <= 32 && !done && qy + d <= 255; ++d) {
                for (int m = m0; m <= std::min(top, m0 + 8); ++m) {
                    Trial t;
                    if (!run(m, uint8_t(qy + d), true, t, kind)) return QualityResult::Failed;
                    if (!meets(t)) continue;    // one more vertex
                    if (t.sse >= sse_min) {     // in the window
                        best = std::move(t);
                        done = true;
                    }
                    break;  // meets: in the window or still over it (a coarser step next)
                }
            }
        }
        return QualityResult::Done;
    }

    // Sharp edges on or off for the next encode(). The samples stay: the
    // farthest point samples do not depend on the edges (the error-driven
    // ones do, so only a geodesic encoder may be reused this way).
    void set_edges(bool edges) {
        params_.edges = edges;
        drop_fits();
    }
    bool samples_independent_of_edges() const { return params_.mesh != MeshMode::Adaptive && params_.vertices == 0; }

    // defer_lines: under a rate, the line stage waits for refill_lines()
    // (`auto` runs it on its winning candidate only).
    Status encode(std::vector<uint8_t>& out, EncodeStats* stats, bool defer_lines = false) {
        const int64_t pixels = int64_t(L_.grid_w) * L_.grid_h;
        Trial best;
        // Line edges: in the one trial of an exact vertex count, after the
        // search under a rate, not under a quality (its search for the
        // smallest file in a PSNR window is not redone with them).
        lines_level_ = 0;
        if (params_.vertices > 0) {
            int m = int(std::clamp<int64_t>(params_.vertices, 4, pixels));
            sample(m);
            int q = params_.quality > 0 ? params_.quality : -1;
            uint8_t qy = q > 0 ? step_index_for_quality(q) : uint8_t(128);
            lines_level_ = lines_wanted() ? 1 : 0;
            if (!run(std::min(m, max_vertices()), qy, true, best, geodesic_meshing() ? Kind::GeodesicExact : Kind::SamplesDelaunay))
                return Status::failure("gtri: triangulation failed");
        } else if (params_.target_bpp <= 0 && params_.quality > 0) {
            const int q = std::min(params_.quality, 100);
            const double ceiling = q >= 100 ? std::numeric_limits<double>::infinity() : quality_psnr(q + 1);
            // The vertex count a quality needs is not known beforehand:
            // samples four times as many as the last time until the floor is
            // within reach (both samplings are deterministic).
            int cap = int(std::min<int64_t>(pixels, 1024));
            if (samples_.empty() || !samples_independent_of_edges() || requested_samples_ < cap) sample(cap);
            for (;;) {
                QualityResult r = encode_to_quality(quality_psnr(q), ceiling, best);
                if (r == QualityResult::Failed) return Status::failure("gtri: triangulation failed");
                if (r == QualityResult::Done) break;
                // (Sampled again from the start: the error-driven sampling
                // seeds with cap/16 farthest points, and continuing from the
                // smaller cap's order made camera at Q 40 0.35 bpp, not 0.30.)
                cap = int(std::min<int64_t>(pixels, int64_t(cap) * 4));
                drop_fits();
                sample(cap);
            }
        } else {
            const bool by_default = params_.target_bpp <= 0;
            double bpp = by_default ? default_bpp(int64_t(L_.width) * L_.height) : params_.target_bpp;
            double bits = bpp * double(L_.width) * double(L_.height);
            size_t budget = size_t(std::floor(bits / 8.0));
            if (by_default) {
                std::vector<uint8_t> meta;
                write_metadata(in_.metadata, meta);
                budget += meta.size();
            }
            // No file spends fewer than ~8 bits a vertex (position, value, flips):
            // more samples than bits/7 are never used.
            int cap = int(std::clamp<double>(bits / 7.0 + 16.0, 4.0, double(pixels)));
            if (samples_.empty() || !samples_independent_of_edges()) sample(cap);
            Status s = encode_to_budget(budget, best);
            if (s) {
                budget_ = budget;
                line_refill_pending_ = true;
                if (!defer_lines) refill_lines(best);
            }
            if (!s) {
                // Only an explicit rate is a hard limit; a quality setting on
                // a tiny image gets the smallest file there is.
                if (params_.target_bpp > 0) return s;
                if (!run(4, 144, true, best, Kind::SamplesDelaunay)) return Status::failure("gtri: triangulation failed");
            }
        }
        best_ = best;
        return report(best, out, stats);
    }

    // The line stage of a rate-controlled encode() made with defer_lines:
    // out and stats become those of the better file. Runs once.
    Status refill_lines(std::vector<uint8_t>& out, EncodeStats* stats) {
        if (!line_refill_pending_) return Status::success();
        Trial best = best_;
        if (!refill_lines(best)) return Status::success();
        best_ = best;
        return report(best, out, stats);
    }
    // Threads for the per-triangle work from now on (the same results).
    void set_inner_threads(int threads) { inner_threads_ = std::max(1, threads); }

private:
    // Line edges last, on the mesh and step the search chose: the budget
    // filled again with them from its vertex count, kept if better. (In the
    // search itself they made the rate searches wander: pic5 at 0.1 bpp ended
    // a candidate at 171 vertices and 107 lines, 22.0 dB against 27.2
    // without lines.) True if `best` changed.
    bool refill_lines(Trial& best) {
        line_refill_pending_ = false;
        const double samples_n = double(L_.width) * L_.height * L_.channels;
        if (!lines_wanted() || best.sse <= kExactMse * samples_n) return false;  // (an exact fit needs none)
        const Trial without = best;
        // Each price is a fill of its own (new fits, camera at 512²: +42 %
        // time with three): the two that won most often, and none at effort
        // 1 (one fill took it 1.2 -> 1.6 s).
        const int levels = params_.effort >= 2 ? int(std::size(kLinePriceScale)) : 0;
        bool changed = false;
        for (int level = 1; level <= levels; ++level) {
            lines_level_ = level;
            Trial with;
            const bool ok = fill_budget(budget_, without.q, with, Kind(without.kind), without.samples);
            // (Kept within the rate promise: lines that leave the file below
            // 96 % of the budget, where the plain one was not, are not taken;
            // phantom at 0.05 bpp ended at 0.948.)
            const double floor = std::min(double(without.file.size()), kLineRateFloor * double(budget_));
            if (ok && with.sse < best.sse && double(with.file.size()) >= floor) {
                best = std::move(with);
                changed = true;
            }
        }
        lines_level_ = 0;
        return changed;
    }

    // The file of trial `best` and its statistics.
    Status report(const Trial& best, std::vector<uint8_t>& out, EncodeStats* stats) {
        out = best.file;
        if (stats) {
            // The chosen trial's fit and sharp edges (rebuilt, the same, if
            // they were let go).
            const std::shared_ptr<Fit> fit = fit_for(best.samples, Kind(best.kind));
            if (!fit) return Status::failure("gtri: triangulation failed");
            const std::shared_ptr<const SharpSpline> spline = fit->sharp.empty() ? nullptr : sharp_spline(*fit, best.q);
            if (!fit->sharp.empty() && !spline) return Status::failure("gtri: triangulation failed");
            stats->vertices = uint32_t(best.vertices);
            stats->triangles = uint32_t(fit->mesh.tris.size());
            stats->flips = uint32_t(fit->flips);
            stats->bytes = out.size();
            stats->position_bits = best.bits.positions;
            stats->connectivity_bits = best.bits.connectivity;
            stats->sharp_edge_bits = best.bits.sharp_edges;
            const auto& coefficients = spline ? spline->coefficients : fit->coefficients;
            stats->unknowns = uint32_t(coefficients.empty() ? 0 : coefficients[0].size());
            stats->coefficient_bits = best.bits.coefficients;
            double n = double(L_.width) * L_.height * L_.channels;
            double mse = best.sse / n;
            stats->psnr = mse > 0 ? 10.0 * std::log10(1.0 / mse) : 99.0;
            stats->mesh = to_mesh_with_sharp_edges(fit->mesh, spline ? spline->sharp : fit->sharp);
            stats->mesh.line_edges = best.lines;
            stats->line_bits = best.bits.lines;
            stats->mesh_fallback = fit->fallback;
            stats->repairs = uint32_t(fit->repairs);
            stats->position_shift = position_shift_;
        }
        return Status::success();
    }

    const EncodeInput& in_;
    EncodeParams params_;
    std::shared_ptr<const CodedImage> image_;
    PlaneLayout L_;
    std::vector<const float*> planes_;  // image_'s coded planes
    const PlaneMoments* moments_;       // their row prefix sums (the fits' pixel sums)
    Header header_;
    std::vector<std::string> names_;
    size_t fixed_bytes_ = 0;  // container + metadata: the part of the file that does not grow with the mesh
    SeedCache* seed_cache_ = nullptr;  // shared with the other adaptive candidates, if any
    int seed_divisor_ = 16;
    int inner_threads_ = 1;  // threads for the per-triangle work of one candidate
    bool corner_seeds_ = false;  // geodesic sampling starts from corner_points()
    int position_shift_ = 0;     // the vertex lattice (position_grid.h)
    double relocation_gain_;     // relocate_vertices' least gain; < 0: no relocation
    std::unique_ptr<FarthestPointMesher> mesher_;
    std::vector<int32_t> samples_;  // vertex candidates in insertion order
    int requested_samples_ = 0;     // the count sample() was asked for (samples_ may hold fewer)
    std::map<int64_t, std::shared_ptr<Fit>> fits_;
    std::map<int64_t, uint64_t> fit_used_;  // last use of each fit (evict_samples_fits)
    uint64_t use_clock_ = 0;
    struct RunMemo {
        Trial trial;
        Payload payload;          // the values, until measured
        std::shared_ptr<Fit> fit;  // the mesh, until measured
        bool measured = false;
    };
    std::map<std::tuple<int, int, int>, RunMemo> runs_;  // (count, kind (+ 4 with lines), step index)
    // > 0: trials choose line edges (line_edges.h), their bits priced at
    // kLinePriceScale[lines_level_ - 1] times the quantiser's price.
    int lines_level_ = 0;
    // Snaps chosen without their bit price (shrink_if_exact).
    bool free_snaps_ = false;
    Trial best_;                        // encode()'s file, for refill_lines()
    size_t budget_ = 0;                 // its byte budget, under a rate
    bool line_refill_pending_ = false;  // encode() deferred its line stage
};

}  // namespace

double quality_psnr(int quality) { return 15.0 + 0.35 * double(std::clamp(quality, 1, 100)); }

static Status encode_file(const EncodeInput& in, const EncodeParams& requested, std::vector<uint8_t>& out,
                          EncodeStats* stats);

Status encode(const EncodeInput& in, const EncodeParams& requested, std::vector<uint8_t>& out, EncodeStats* stats) {
    Status s = encode_file(in, requested, out, stats);
    // A vertex count fixes the file's size; with a rate beside it the rate
    // is a promise the file must keep.
    if (s && requested.target_bpp > 0 && requested.vertices > 0) {
        const size_t budget =
            size_t(std::floor(requested.target_bpp * double(in.image->width) * double(in.image->height) / 8.0));
        if (out.size() > budget) {
            s = Status::failure("gtri: " + std::to_string(requested.vertices) + " vertices take " +
                                std::to_string(out.size()) + " bytes, above the " + std::to_string(budget) +
                                " bytes of the rate asked for (gtri:bpp); ask for fewer vertices or drop one of "
                                "the two");
            out.clear();
        }
    }
    return s;
}

static Status encode_file(const EncodeInput& in, const EncodeParams& requested, std::vector<uint8_t>& out,
                          EncodeStats* stats) {
    if (!in.image) return Status::failure("gtri: no image given");
    const Image& img = *in.image;
    if (img.width <= 0 || img.height <= 0) return Status::failure("gtri: cannot encode an empty (zero-size) image");
    if (img.channels < 1 || img.channels > kMaxChannels)
        return Status::failure("gtri: supports 1 to 4 channels, not " + std::to_string(img.channels));
    if (uint32_t(img.width) > kMaxDimension || uint32_t(img.height) > kMaxDimension ||
        uint64_t(img.width) * uint64_t(img.height) > kMaxPixels)
        return Status::failure("gtri: image exceeds the size limit (65536 per side, 2^28 pixels)");
    // The format holds 2^28 pixels; the encoder stops at 2^26 by design: it
    // needs about 125 bytes and tens of microseconds a pixel (bench/notes.md,
    // "Speed, memory and large images"), so 2^26 pixels already take some
    // 8 GB and most of an hour.
    if (uint64_t(img.width) * uint64_t(img.height) > kMaxEncodePixels)
        return Status::failure("gtri: the encoder accepts at most 2^26 pixels (e.g. 8192 x 8192); this image has " +
                               std::to_string(uint64_t(img.width) * uint64_t(img.height)) +
                               " (decoding such files is supported)");
    if (img.data.size() != size_t(img.width) * img.height * img.channels)
        return Status::failure("gtri: pixel buffer does not match the image size");
    if (!in.channel_names.empty() && int(in.channel_names.size()) != img.channels)
        return Status::failure("gtri: channel name count does not match the channel count");
    if (requested.target_bpp < 0 || !std::isfinite(requested.target_bpp))
        return Status::failure("gtri: the target bpp must be a positive number");
    if (requested.effort < 0 || requested.effort > 3)
        return Status::failure("gtri: the effort must be 1, 2 or 3 (0: chosen by size), not " +
                               std::to_string(requested.effort));
    // The effort chosen by size: 3 up to 2^19 pixels, 2 above (as good
    // there, kFullSearchPixels), and above 2^23 pixels the fastest one,
    // which is also the better there (4096-pixel upscales of camera, phantom
    // and pic5: +0.1 to +0.5 dB at a tenth of the time, bench/notes.md,
    // session 14).
    EncodeParams params = requested;
    const int64_t pixels = int64_t(img.width) * img.height;
    if (params.effort == 0) params.effort = pixels > kHugeImagePixels ? 1 : pixels > kFullSearchPixels ? 2 : 3;
    try {
        const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
        const int threads = params.threads > 0 ? params.threads : int(hw);
        if (params.mesh != MeshMode::Auto) {
            Encoder enc(in, params, nullptr, 16, threads);
            return enc.encode(out, stats);
        }
        // No mesh wins everywhere (bench/notes.md): the error-driven mesh at
        // most rates, the paper's geodesic mesh at the lowest, where its
        // triangles follow image edges. With sharp edges on, the adaptive
        // mesh is tried with and without them (its sampling differs: with
        // them it puts vertices on steps) and the geodesic mesh with them
        // only: chosen by rate-distortion, they never lost to the same mesh
        // without them (bench/notes.md, session 5). Keep the best.
        struct Candidate {
            MeshMode mode;
            bool edges;
            int effort;                // the lowest effort that tries it
            double anisotropy = -1.0;  // < 0: the rule of params_for
            int seed_divisor = 16;     // adaptive: count / seed_divisor geodesic seeds
            bool corners = false;      // geodesic: sampling starts from corner points
            int position_shift = 0;    // the vertex lattice (position_grid.h)
        };
        // The efforts: dropping any one candidate costs 1-4 dB summed over
        // the corpus at four rates; of single candidates the adaptive mesh
        // without edges at count/6 seeds loses least, and with the sharp
        // edges' adaptive and geodesic meshes it loses 7 dB summed at about
        // 0.6 of the time (bench/notes.md, session 11).
        std::vector<Candidate> all = {{MeshMode::Adaptive, false, 3}};
        if (params.edges) {
            all.push_back({MeshMode::Adaptive, true, 2});
            all.push_back({MeshMode::Geodesic, true, 2});
            // The geodesic mesh again, its sampling started from the image's
            // corner points: on geometric images +0.2 to +1.2 dB where the
            // geodesic mesh wins (bench/notes.md, session 14).
            all.push_back({MeshMode::Geodesic, true, 3, -1.0, 16, true});
        } else {
            all.push_back({MeshMode::Geodesic, false, 2});
        }
        // The adaptive meshes again with more seeds: which samples an image
        // rewards is chaotic (seeds at count/6 instead of /16 moved single
        // points by -2.9 to +2.5 dB, +0.9 summed), so both run and the
        // better stays.
        all.push_back({MeshMode::Adaptive, false, 1, -1.0, 6});
        if (params.edges) all.push_back({MeshMode::Adaptive, true, 3, -1.0, 6});
        // At the lowest rates the geodesic mesh's standalone alpha 1.5 beats
        // the 1.0 of `auto` on some images and loses on others (bench/notes.md,
        // session 5); files there are small and fast to make, so both run.
        const double target_bpp = params.target_bpp > 0 ? params.target_bpp
                                  : params.vertices > 0 || params.quality > 0 ? 0.0
                                                                             : default_bpp(pixels);
        if (params.edges && params.anisotropy < 0 && target_bpp > 0 && target_bpp < kLowRateBpp) {
            all.push_back({MeshMode::Geodesic, true, 3, 1.5});
            all.push_back({MeshMode::Geodesic, true, 3, 1.5, 16, true});
        }
        // At low rates a vertex's position is a third to a half of its bits:
        // the adaptive meshes again on the lattice of every other pixel,
        // which saves about two of them (bench/notes.md, session 19); each
        // of the four won somewhere (aloe_depth, smarties).
        const bool lattice_search = params.position_shift < 0 && target_bpp > 0 && target_bpp < kLatticeBpp &&
                                    params.target_bpp > 0;
        if (lattice_search) {
            const size_t n = all.size();
            // (Not at the fastest effort: one candidate there, 0.8 s at 512²;
            // with its copy on the lattice 2.6 s.)
            for (size_t k = 0; k < n; ++k)
                if (all[k].mode == MeshMode::Adaptive) {
                    all.push_back(all[k]);
                    all.back().position_shift = 1;
                    all.back().effort = std::max(all[k].effort, 2);
                }
            // Of the geodesic ones, the plain mesh with sharp edges, which
            // alone won on the lattice (0.05 bpp: camera +0.31, logo +0.48;
            // the others lost 0.3-0.5 to their pixel meshes).
            if (params.edges) all.push_back({MeshMode::Geodesic, true, 3, -1.0, 16, false, 1});
        }
        std::vector<Candidate> candidates;
        for (const Candidate& c : all)
            if (c.effort <= params.effort) candidates.push_back(c);
        // The first runs alone, first (below): an adaptive one (every effort has one).
        const auto first_adaptive = std::find_if(candidates.begin(), candidates.end(),
                                                 [](const Candidate& c) { return c.mode == MeshMode::Adaptive; });
        std::rotate(candidates.begin(), first_adaptive, first_adaptive + 1);
        // Candidates are independent, except that the two geodesic ones
        // share their farthest point samples (the costliest part). Tasks:
        // the geodesic pair on one encoder, each adaptive candidate alone;
        // run `threads` at a time, then choose exactly as a serial run would
        // (in order, stopping once the best is exact), so the file does not
        // depend on the thread count.
        struct Result {
            Status status = Status::failure("not run");
            EncodeStats stats;
            std::vector<uint8_t> file;
        };
        std::vector<Result> results(candidates.size());
        const double exact_psnr = -10.0 * std::log10(kExactMse);
        auto guarded = [&](size_t k, const std::function<void()>& f) {
            try {
                f();
            } catch (const std::bad_alloc&) {
                results[k].status = Status::failure("gtri: out of memory while encoding");
            } catch (const std::exception& e) {
                results[k].status = Status::failure(std::string("gtri: encoder error: ") + e.what());
            }
        };
        auto params_for = [&](size_t k) {
            EncodeParams p = params;
            p.mesh = candidates[k].mode;
            p.edges = candidates[k].edges;
            if (params.position_shift < 0) p.position_shift = candidates[k].position_shift;
            // Under rate control with sharp edges beside it, the geodesic
            // mesh does better with alpha 1.0 than with its standalone
            // default 1.5 (bench/notes.md, "alpha under rate control").
            if (p.anisotropy < 0 && p.mesh == MeshMode::Geodesic) p.anisotropy = 1.0;
            if (candidates[k].anisotropy >= 0) p.anisotropy = candidates[k].anisotropy;
            return p;
        };
        auto is_exact = [&](size_t k) { return results[k].status && results[k].stats.psnr >= exact_psnr; };
        // A candidate needs about 125 bytes a pixel at its peak; past 2^22
        // pixels (2048 x 2048) they run one at a time so that memory stays
        // that of one (bench/notes.md, "Large images").
        const bool large = int64_t(img.width) * img.height > kLargeImagePixels;
        int densest = 16;
        for (const Candidate& c : candidates) densest = std::min(densest, c.seed_divisor);
        SeedCache adaptive_seeds(densest);
        const auto image = std::make_shared<const CodedImage>(in, params.snaps);
        // Jobs 0 .. count - 1 on up to `workers` threads (one of them the
        // caller's), each taking the next; none starts once stop() holds.
        auto run_jobs = [](size_t count, size_t workers, const std::function<void(size_t)>& job,
                           const std::function<bool()>& stop) {
            std::atomic<size_t> next{0};
            auto worker = [&] {
                for (size_t i; !stop() && (i = next.fetch_add(1)) < count;) job(i);
            };
            std::vector<std::thread> pool;
            for (size_t i = 1; i < std::min(workers, count); ++i) pool.emplace_back(worker);
            worker();
            for (std::thread& t : pool) t.join();
        };
        // A task: candidate indices encoded one after another, on one
        // encoder where they share samples.
        std::vector<std::vector<size_t>> tasks;
        std::vector<size_t> geodesic;
        for (size_t k = 0; k < candidates.size(); ++k) {
            // (Only geodesic candidates of one metric share samples.)
            if (candidates[k].mode == MeshMode::Geodesic && params.vertices == 0 && candidates[k].anisotropy < 0 &&
                !candidates[k].corners && candidates[k].position_shift == 0)
                geodesic.push_back(k);
            else tasks.push_back({k});
        }
        if (!geodesic.empty()) tasks.insert(tasks.begin() + std::min<ptrdiff_t>(1, ptrdiff_t(tasks.size())), geodesic);
        const size_t workers = large ? 1 : std::min(size_t(threads), tasks.size());
        // One candidate at a time (or only one): it has the threads to itself.
        const int inner_threads = workers <= 1 ? threads : 1;
        // Under a quality setting the smallest file of those in the quality's
        // PSNR window wins (then of those above its floor); under a rate, the
        // best PSNR.
        const bool by_quality = params.target_bpp <= 0 && params.vertices <= 0 && params.quality > 0;
        auto rank = [&](size_t k) {
            if (!by_quality) return 0;
            const int q = std::min(params.quality, 100);
            const double p = results[k].stats.psnr;
            if (p < quality_psnr(q)) return 2;
            return q < 100 && p >= quality_psnr(q + 1) ? 1 : 0;
        };
        auto beats = [&](size_t k, size_t j) {
            if (!by_quality) return results[k].stats.psnr > results[j].stats.psnr;
            if (rank(k) != rank(j)) return rank(k) < rank(j);
            if (rank(k) == 2) return results[k].stats.psnr > results[j].stats.psnr;
            return results[k].file.size() < results[j].file.size();
        };
        // The line stage (rate control, effort 2 and up) runs on the best
        // kLineCandidates candidates of the search alone: they keep their
        // encoders for it, the others let theirs go as they finish, so
        // memory is that of the running candidates and two more. (On every
        // candidate it had cost the default some 40 % of its time; on the
        // winner alone pic5 at 0.1 bpp lost 1.04 dB, its second candidate
        // gaining 1.49 dB from lines and its first 0.18: bench/notes.md,
        // session 17.) Above 2^22 pixels, where the candidates run one at a
        // time for memory's sake, each runs its line stage itself, as before.
        const bool line_stage = params.lines && params.effort >= 2 && params.vertices <= 0 && !by_quality && !large;
        struct Kept {
            size_t k;
            std::unique_ptr<Encoder> encoder;  // null: it went on to another candidate of its task
        };
        std::mutex kept_mutex;
        std::vector<Kept> kept;  // the best finished so far, best first (the first of equals)
        kept.reserve(kLineCandidates + 1);  // (keep() allocates nothing on the worker threads)
        auto keep = [&](size_t k, std::unique_ptr<Encoder> enc) {
            std::lock_guard<std::mutex> lock(kept_mutex);
            if (!line_stage || !results[k].status) return;
            kept.push_back({k, std::move(enc)});
            std::sort(kept.begin(), kept.end(), [&](const Kept& a, const Kept& b) {
                return beats(a.k, b.k) || (!beats(b.k, a.k) && a.k < b.k);
            });
            if (kept.size() > kLineCandidates) kept.pop_back();
        };
        auto run_task = [&](const std::vector<size_t>& ks) {
            std::unique_ptr<Encoder> shared;
            for (size_t k : ks) {
                // An exact earlier result of the task makes the rest moot.
                if (k != ks.front() && is_exact(ks.front())) return;
                guarded(k, [&] {
                    EncodeParams p = params_for(k);
                    if (shared && shared->samples_independent_of_edges()) {
                        shared->set_edges(p.edges);
                    } else {
                        shared = std::make_unique<Encoder>(in, p, &adaptive_seeds, candidates[k].seed_divisor,
                                                           inner_threads, candidates[k].corners, true, image);
                    }
                    results[k].status = shared->encode(results[k].file, &results[k].stats, line_stage);
                });
                // (A shared encoder holds its last candidate's search.)
                if (k != ks.back()) keep(k, nullptr);
            }
            keep(ks.back(), std::move(shared));
        };
        // The first task is the first candidate alone (an adaptive mesh):
        // when it is exact (constant or planar images), nothing after it can
        // be chosen, so no further task starts.
        std::atomic<bool> first_is_exact{false};
        auto run_in_order = [&](size_t t) {
            run_task(tasks[t]);
            if (t == 0 && is_exact(0)) first_is_exact = true;
        };
        run_jobs(tasks.size(), workers, run_in_order, [&] { return bool(first_is_exact); });
        if (line_stage) {
            // Their line stages, on the threads (the same files either way).
            std::vector<Kept*> todo;
            for (Kept& c : kept)
                if (!is_exact(c.k)) todo.push_back(&c);
            const size_t line_workers = std::min(size_t(threads), todo.size());
            auto refill = [&](Kept& c) {
                Result& r = results[c.k];
                guarded(c.k, [&] {
                    const int inner = line_workers <= 1 ? threads : 1;
                    if (c.encoder) {
                        c.encoder->set_inner_threads(inner);
                        r.status = c.encoder->refill_lines(r.file, &r.stats);
                    } else {
                        Encoder enc(in, params_for(c.k), &adaptive_seeds, candidates[c.k].seed_divisor, inner,
                                    candidates[c.k].corners, true, image);
                        r.status = enc.encode(r.file, &r.stats);
                    }
                });
                c.encoder.reset();
            };
            run_jobs(todo.size(), line_workers, [&](size_t i) { refill(*todo[i]); }, [] { return false; });
        }
        int pick = -1;
        Status first_error = Status::success();
        for (size_t k = 0; k < candidates.size(); ++k) {
            // An exact fit (constant or planar image) cannot be beaten.
            if (pick >= 0 && results[size_t(pick)].stats.psnr >= exact_psnr) break;
            if (!results[k].status) {
                if (first_error) first_error = results[k].status;
                continue;
            }
            if (pick < 0 || beats(k, size_t(pick))) pick = int(k);
        }
        if (pick < 0) return first_error;
        if (lattice_search && candidates[size_t(pick)].position_shift > 0 && !is_exact(size_t(pick))) {
            // The winner won on the lattice: its coarser lattices next, one
            // at a time while they win (aloe_depth at 0.05 bpp: +0.22 dB on
            // the lattice of every 4th pixel, smarties +1.2; bench/notes.md,
            // session 19). One candidate, all the threads.
            candidates.reserve(candidates.size() + kMaxPositionShift);
            results.reserve(results.size() + kMaxPositionShift);
            while (candidates[size_t(pick)].position_shift < kMaxPositionShift) {
                Candidate next = candidates[size_t(pick)];
                ++next.position_shift;
                candidates.push_back(next);
                results.emplace_back();
                const size_t k = candidates.size() - 1;
                guarded(k, [&] {
                    Encoder enc(in, params_for(k), &adaptive_seeds, next.seed_divisor, threads, next.corners, true,
                                image);
                    results[k].status = enc.encode(results[k].file, &results[k].stats);
                });
                if (!results[k].status || !beats(k, size_t(pick))) break;
                pick = int(k);
            }
        }
        out = std::move(results[size_t(pick)].file);
        if (stats) *stats = std::move(results[size_t(pick)].stats);
        return Status::success();
    } catch (const std::bad_alloc&) {
        return Status::failure("gtri: out of memory while encoding");
    } catch (const std::exception& e) {
        return Status::failure(std::string("gtri: encoder error: ") + e.what());
    }
}

}  // namespace gtri
