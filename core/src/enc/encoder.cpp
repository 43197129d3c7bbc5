// gtri::encode: the request checked (encode_config.h), then one candidate
// encoder for a single mesh mode, or for MeshMode::Auto the candidates of
// its plan (candidate_plan.h) run on the threads, the line stage on the
// best of them, the pick, and the coarser vertex lattices while they win.
// The file never depends on the thread count: candidates are chosen exactly
// as a serial run in plan order would choose them. docs/ENCODER.md.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <memory>
#include <mutex>
#include <new>
#include <thread>

#include "common/parallel.h"
#include "common/position_grid.h"
#include "enc/candidate_encoder.h"
#include "enc/candidate_plan.h"
#include "enc/encode_config.h"
#include "enc/encoder_testing.h"
#include "enc/flat_blocks.h"
#include "enc/photograph_trial.h"
#include "enc/reduced_palette.h"
#include "enc/texture_layer.h"
#include "format/container.h"
#include "format/metadata.h"
#include "format/palette_coder.h"
#include "gtri/codec.h"

namespace gtri {

std::atomic<size_t> fit_cache_limit_for_tests{0};

namespace {

struct CandidateResult {
    Status status = Status::failure("not run");
    EncodeStats stats;
    std::vector<uint8_t> file;
};

// Which of two candidates' results is better: under a rate (or a vertex
// count) the higher PSNR; under a quality the smallest file of those in the
// quality's PSNR window, then of those above its floor, then the highest PSNR.
class Ranking {
public:
    Ranking(const EncodeParams& params, const std::vector<CandidateResult>& results)
        : by_quality_(params.target_bpp <= 0 && params.vertices <= 0 && params.quality > 0),
          quality_(std::min(params.quality, 100)), results_(results) {}
    bool by_quality() const { return by_quality_; }
    bool beats(size_t k, size_t j) const {
        const CandidateResult& a = results_[k];
        const CandidateResult& b = results_[j];
        if (!by_quality_) return a.stats.psnr > b.stats.psnr;
        if (rank(a) != rank(b)) return rank(a) < rank(b);
        if (rank(a) == 2) return a.stats.psnr > b.stats.psnr;
        return a.file.size() < b.file.size();
    }

private:
    int rank(const CandidateResult& r) const {
        if (r.stats.psnr < quality_psnr(quality_)) return 2;
        return quality_ < 100 && r.stats.psnr >= quality_psnr(quality_ + 1) ? 1 : 0;
    }
    const bool by_quality_;
    const int quality_;
    const std::vector<CandidateResult>& results_;
};

// MeshMode::Auto: every candidate of the plan, the best kept.
// `picked`, if given, gets the winning candidate.
Status encode_auto(const EncodeInput& in, const EncodeParams& params, int threads, ProgressMeter* progress,
                   std::vector<uint8_t>& out, EncodeStats* stats, Candidate* picked = nullptr) {
    const Image& img = *in.image;
    const int64_t pixels = int64_t(img.width) * img.height;
    const double target_bpp = params.target_bpp > 0                       ? params.target_bpp
                              : params.vertices > 0 || params.quality > 0 ? 0.0
                                                                          : default_bpp(pixels, img.channels);
    CandidatePlan plan = plan_candidates(params, target_bpp);
    std::vector<Candidate>& candidates = plan.candidates;
    std::vector<CandidateResult> results(candidates.size());
    const Ranking ranking(params, results);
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
    auto is_exact = [&](size_t k) { return results[k].status && results[k].stats.psnr >= exact_psnr; };
    // A candidate needs about 125 bytes a pixel at its peak (more with many
    // channels); past kLargeImagePixels (memory_bound) they run one at a time
    // so that memory stays that of one.
    const bool large = pixels > kLargeImagePixels;
    SeedCache adaptive_seeds(plan.densest_seed_divisor);
    const auto image = std::make_shared<const CodedImage>(in, params.snaps, params.transfer);
    auto options_for = [&](size_t k, int inner_threads) {
        CandidateOptions o;
        o.seeds = &adaptive_seeds;
        o.seed_divisor = candidates[k].seed_divisor;
        o.inner_threads = inner_threads;
        o.corner_seeds = candidates[k].corners;
        o.structure = candidates[k].structure;
        o.relocate_geodesic = true;
        o.image = image;
        o.progress = progress;
        return o;
    };
    auto unit_done = [&] {
        if (progress) progress->unit_done();
    };
    const size_t workers = memory_bound(pixels, img.channels) ? 1 : std::min(size_t(threads), plan.tasks.size());
    // One candidate at a time (or only one): it has the threads to itself.
    const int inner_threads = workers <= 1 ? threads : 1;
    // The line stage (rate control, effort 2 and up) runs on the best
    // kLineCandidates candidates of the search alone: they keep their
    // encoders for it, the others let theirs go as they finish, so memory is
    // that of the running candidates and two more. Above kLargeImagePixels,
    // where the candidates run one at a time for memory's sake, each runs its
    // line stage itself.
    const bool line_stage =
        params.lines && params.effort >= 2 && params.vertices <= 0 && !ranking.by_quality() && !large;
    // The units of progress: the candidates, and the line stages to come.
    if (progress) progress->start(int(candidates.size() + (line_stage ? kLineCandidates : 0)));
    struct Kept {
        size_t k;
        std::unique_ptr<CandidateEncoder> encoder;  // null: it went on to another candidate of its task
    };
    std::mutex kept_mutex;
    std::vector<Kept> kept;             // the best finished so far, best first (the first of equals)
    kept.reserve(kLineCandidates + 1);  // (keep() allocates nothing on the worker threads)
    auto keep = [&](size_t k, std::unique_ptr<CandidateEncoder> enc) {
        std::lock_guard<std::mutex> lock(kept_mutex);
        if (!line_stage || !results[k].status) return;
        kept.push_back({k, std::move(enc)});
        std::sort(kept.begin(), kept.end(), [&](const Kept& a, const Kept& b) {
            return ranking.beats(a.k, b.k) || (!ranking.beats(b.k, a.k) && a.k < b.k);
        });
        if (kept.size() > kLineCandidates) kept.pop_back();
    };
    auto run_task = [&](const std::vector<size_t>& ks) {
        std::unique_ptr<CandidateEncoder> shared;
        for (size_t k : ks) {
            // An exact earlier result of the task makes the rest moot.
            if (k != ks.front() && is_exact(ks.front())) return;
            guarded(k, [&] {
                EncodeParams p = candidate_params(params, candidates[k]);
                if (shared && shared->samples_independent_of_edges()) shared->set_edges(p.edges);
                else shared = std::make_unique<CandidateEncoder>(in, p, options_for(k, inner_threads));
                results[k].status = shared->encode(results[k].file, &results[k].stats, line_stage);
            });
            unit_done();
            // (A shared encoder holds its last candidate's search.)
            if (k != ks.back()) keep(k, nullptr);
        }
        keep(ks.back(), std::move(shared));
    };
    // The first task is the first candidate alone (an adaptive mesh): when it
    // is exact (constant or planar images), nothing after it can be chosen,
    // so no further task starts.
    std::atomic<bool> first_is_exact{false};
    parallel_jobs(
        plan.tasks.size(), workers,
        [&](size_t t) {
            run_task(plan.tasks[t]);
            if (t == 0 && is_exact(0)) first_is_exact = true;
        },
        [&] { return bool(first_is_exact); });
    if (line_stage) {
        // Their line stages, on the threads (the same files either way).
        std::vector<Kept*> todo;
        for (Kept& c : kept)
            if (!is_exact(c.k)) todo.push_back(&c);
        const size_t line_workers = std::min(size_t(threads), todo.size());
        const int inner = line_workers <= 1 ? threads : 1;
        parallel_jobs(todo.size(), line_workers, [&](size_t i) {
            Kept& c = *todo[i];
            CandidateResult& r = results[c.k];
            guarded(c.k, [&] {
                if (c.encoder) {
                    c.encoder->set_inner_threads(inner);
                    r.status = c.encoder->refill_lines(r.file, &r.stats);
                } else {
                    CandidateEncoder enc(in, candidate_params(params, candidates[c.k]), options_for(c.k, inner));
                    r.status = enc.encode(r.file, &r.stats);
                }
            });
            c.encoder.reset();
            unit_done();
        });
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
        if (pick < 0 || ranking.beats(k, size_t(pick))) pick = int(k);
    }
    if (pick < 0) return first_error;
    if (plan.lattice_search && candidates[size_t(pick)].position_shift > 0 && !is_exact(size_t(pick))) {
        // The winner won on the lattice: its coarser lattices next, one at a
        // time while they win. One candidate, all the threads.
        candidates.reserve(candidates.size() + kMaxPositionShift);
        results.reserve(results.size() + kMaxPositionShift);
        while (candidates[size_t(pick)].position_shift < kMaxPositionShift) {
            Candidate next = candidates[size_t(pick)];
            ++next.position_shift;
            candidates.push_back(next);
            results.emplace_back();
            const size_t k = candidates.size() - 1;
            if (progress) progress->add_units(1);
            guarded(k, [&] {
                CandidateEncoder enc(in, candidate_params(params, next), options_for(k, threads));
                results[k].status = enc.encode(results[k].file, &results[k].stats);
            });
            unit_done();
            if (!results[k].status || !ranking.beats(k, size_t(pick))) break;
            pick = int(k);
        }
    }
    out = std::move(results[size_t(pick)].file);
    if (stats) *stats = std::move(results[size_t(pick)].stats);
    if (picked) *picked = candidates[size_t(pick)];
    return Status::success();
}

// The texture layer's trials (texture_layer.h) after the mesh search gave
// `out` with candidate `picked`: the layer over a four-corner mesh, and at
// efforts 2 and 3 over the same candidate's mesh on kTextureMeshShare of the
// budget (one candidate, not the search again), in both transforms, and
// when the spatial one wins there, spatially over the candidate's mesh on
// kSpatialMeshShare; the best PSNR kept.
constexpr double kTextureMeshShare = 0.7;
constexpr double kPhotographMargin = 1.0;  // dB
// The margin for an image of more than kHugeImagePixels with flat blocks
// that is not a drawing (the reduced palette's colour tests): a photograph
// upscaled (camera at 4096², a fifth of its blocks flat) whose mesh, effort
// 1's, took 24 of its 36 s and lost to the layer; drawings and depth maps
// whose trial the layer led (plot at 0.1 bpp by 3.7 dB, aloe_depth at 0.05
// by 1.9) are kept from it by the colour tests and this margin.
constexpr double kLargePhotographMargin = 3.0;  // dB
constexpr double kSpatialMeshShare = 0.45;
constexpr int kTextureUnits = 3;           // of progress: one a trial

// The mesh under a photograph's layer: the four corners, the image's best
// plane, coded as plainly as the format allows.
EncodeParams four_corner_params(const EncodeParams& params) {
    EncodeParams flat = params;
    flat.mesh = MeshMode::Adaptive;
    flat.vertices = 4;
    flat.target_bpp = 0;
    flat.quality = -1;
    flat.edges = flat.lines = false;
    flat.effort = 1;
    flat.position_shift = 0;
    flat.progress = nullptr;
    return flat;
}

// The four-corner mesh's file alone (four_corner_params): what the
// photograph's layer and the palette layers are added to.
bool four_corner_file(const EncodeInput& in, const EncodeParams& params, int threads, std::vector<uint8_t>& file,
                      EncodeStats* stats) {
    CandidateOptions o;
    o.inner_threads = threads;
    CandidateEncoder enc(in, four_corner_params(params), o);
    return bool(enc.encode(file, stats));
}

// `photograph`, if given, is told whether the layer over four corners beat
// the mesh by kPhotographMargin.
Status try_texture(const EncodeInput& in, const EncodeParams& params, const Candidate& picked, int threads,
                   ProgressMeter* progress, std::vector<uint8_t>& out, EncodeStats* stats,
                   bool* photograph_found = nullptr, double photograph_margin = kPhotographMargin) {
    const Image& img = *in.image;
    const double pixels = double(img.width) * double(img.height);
    const size_t budget = params.target_bpp > 0
                              ? std::max(out.size(), size_t(std::floor(params.target_bpp * pixels / 8.0)))
                              : out.size();
    const double mesh_psnr = file_psnr(out, in);
    if (mesh_psnr >= 99.0) return Status::success();
    double best_psnr = mesh_psnr;
    TextureTrial best;
    EncodeStats best_stats;
    bool spatial_best = false;
    auto consider = [&](const std::vector<uint8_t>& mesh_file, const EncodeStats& mesh_stats,
                        TextureTransform transform) {
        TextureTrial t;
        if (!add_texture_layer(mesh_file, in, budget, transform, t) || t.psnr <= best_psnr) return;
        best_psnr = t.psnr;
        best = std::move(t);
        best_stats = mesh_stats;
        spatial_best = transform == TextureTransform::Spatial;
    };
    // (Its three units of progress were reserved before the search.) Over a
    // mesh of its own the layer is tried in both transforms: the wavelet
    // for shading and texture, the spatial one for the one-pixel residual
    // along a flat drawing's edges.
    auto run = [&](const EncodeParams& p, CandidateOptions o, bool wavelet, bool spatial) {
        o.progress = progress;
        if (!(progress && progress->stopped())) {
            CandidateEncoder enc(in, p, o);
            std::vector<uint8_t> file;
            EncodeStats st;
            if (enc.encode(file, &st) && !(progress && progress->stopped())) {
                if (wavelet) consider(file, st, TextureTransform::Wavelet);
                if (spatial) consider(file, st, TextureTransform::Spatial);
            }
        }
        if (progress) progress->unit_done();
    };
    {
        CandidateOptions o;
        o.inner_threads = threads;
        run(four_corner_params(params), o, true, false);
    }
    // A photograph, where the layer over four corners beats the mesh by a
    // margin: over a mesh it does worse still (bench/TRIED.md), so the
    // second trial is skipped.
    const bool photograph = !best.file.empty() && best_psnr > mesh_psnr + photograph_margin;
    if (photograph_found) *photograph_found = photograph;
    // The search's candidate again on a share of the budget, the layer in the rest.
    auto run_share = [&](double share, bool wavelet, bool spatial) {
        EncodeParams part = params;
        part.target_bpp = double(budget) * 8.0 / pixels * share;
        part.progress = nullptr;
        SeedCache seeds(picked.seed_divisor);
        CandidateOptions o;
        o.seeds = &seeds;
        o.seed_divisor = picked.seed_divisor;
        o.inner_threads = threads;
        o.corner_seeds = picked.corners;
        o.structure = picked.structure;
        o.relocate_geodesic = true;
        run(candidate_params(part, picked), o, wavelet, spatial);
    };
    if (params.effort < 2 || photograph) {
        if (progress) {
            progress->unit_done();
            progress->unit_done();
        }
    } else {
        run_share(kTextureMeshShare, true, true);
        // Where the spatial layer won, a smaller mesh leaves it more of the
        // budget: the anti-aliased pixels a coarser mesh misses cost it less
        // than the vertices that would place them (pic5 at 0.2 bpp 37.7 ->
        // 38.8 dB; where it does not win, no third trial).
        if (spatial_best)
            run_share(kSpatialMeshShare, false, true);
        else if (progress)
            progress->unit_done();
    }
    if (best.file.empty()) return Status::success();
    out = std::move(best.file);
    if (stats) {
        *stats = std::move(best_stats);
        stats->bytes = out.size();
        stats->psnr = best_psnr;
        stats->texture_bits = best.texture_bytes * 8;
    }
    return Status::success();
}

// The bytes a rate allows, or the default's (its rate for the pixels and
// the metadata on top, as the candidate encoder counts them).
size_t metadata_bytes(const EncodeInput& in) {
    std::vector<uint8_t> meta;
    write_metadata(in.metadata, kWriteVersion, meta);
    return meta.size();
}

size_t byte_budget(const EncodeInput& in, const EncodeParams& params) {
    const int64_t pixels = int64_t(in.image->width) * in.image->height;
    if (params.target_bpp > 0) return size_t(std::floor(params.target_bpp * double(pixels) / 8.0));
    return size_t(std::floor(default_bpp(pixels, in.image->channels) * double(pixels) / 8.0)) + metadata_bytes(in);
}

// The bits a pixel the budget leaves the pixels once the metadata is paid.
double pixel_bpp(const EncodeInput& in, const EncodeParams& params) {
    const double pixels = double(in.image->width) * double(in.image->height);
    const size_t budget = byte_budget(in, params), meta = metadata_bytes(in);
    return double(budget > meta ? budget - meta : 0) * 8.0 / pixels;
}

// The layer over four corners alone, as try_texture's first trial makes
// it: a photograph's file. False when even its coarsest step overflows.
bool texture_over_corners(const EncodeInput& in, const EncodeParams& params, int threads,
                          std::vector<uint8_t>& out, EncodeStats* stats) {
    std::vector<uint8_t> mesh_file;
    EncodeStats st;
    TextureTrial t;
    if (!four_corner_file(in, params, threads, mesh_file, &st) ||
        !add_texture_layer(mesh_file, in, byte_budget(in, params), TextureTransform::Wavelet, t))
        return false;
    out = std::move(t.file);
    if (stats) {
        *stats = std::move(st);
        stats->bytes = out.size();
        stats->psnr = t.psnr;
        stats->texture_bits = t.texture_bytes * 8;
    }
    return true;
}

// The photograph shortcut (docs/ENCODER.md): an image with almost no flat
// 8 x 8 block (flat_blocks.h) is first encoded as effort 1 encodes it, its
// one mesh candidate and the layer over four corners, on the image reduced
// to at most kTrialPixels (photograph_trial.h) at f times its bits a pixel.
// When the layer beats that mesh by kPhotographMargin, the image is a
// photograph and its file the layer over four corners: the searches of
// efforts 2 and 3, and effort 1's own mesh, rarely find a mesh that beats
// the layer on such images (docs/ENCODER.md gives the figures), at ten to
// twenty-five times the time. Otherwise the search runs as before (the
// trial cost a few tenths of a second). An image too small to reduce is
// its own trial, at effort 2 and up (at effort 1 the trial would be the
// encode). Returns true when the encode is decided: `out` is the file, or
// the callback stopped the encode.
constexpr double kPhotographFlatShare = 0.1;
constexpr float kShortcutProgressShare = 0.1f;

bool photograph_shortcut(const EncodeInput& in, const EncodeParams& params, int threads, ProgressMeter* progress,
                         std::vector<uint8_t>& out, EncodeStats* stats, double margin) {
    TrialInput reduced;
    const bool is_reduced = reduce_for_trial(in, reduced);
    if (!is_reduced && params.effort < 2) return false;
    const EncodeInput& trial = is_reduced ? reduced.input : in;
    EncodeParams fast = params;
    fast.effort = 1;
    // The reduced image at the bytes a unit of length gets in the full one
    // (factor times its bits a pixel): its edges and shapes are as long
    // relative to its side, and that is what a mesh's bytes pay for. At the
    // same bits a pixel, a quarter of the bytes, the layer's lead measures
    // 0.2-0.8 dB below the full image's on most photographs; at this rate
    // 0.2-0.5 below, within the margin (docs/ENCODER.md).
    if (is_reduced) fast.target_bpp = pixel_bpp(in, params) * double(reduced.factor);
    if (progress) progress->set_stage(0.0f, kShortcutProgressShare);
    std::vector<uint8_t> file;
    EncodeStats st;
    Candidate picked{};
    bool photograph = false;
    bool made = encode_auto(trial, fast, threads, progress, file, &st, &picked) &&
                try_texture(trial, fast, picked, threads, progress, file, &st, &photograph, margin);
    if (progress && progress->stopped()) return true;
    if (made && photograph && is_reduced) made = texture_over_corners(in, params, threads, file, &st);
    if (progress && progress->stopped()) return true;
    if (!made || !photograph) {
        if (progress) progress->set_stage(kShortcutProgressShare, 1.0f - kShortcutProgressShare);
        return false;
    }
    if (progress) progress->set_stage(0.0f, 1.0f);
    out = std::move(file);
    if (stats) *stats = std::move(st);
    return true;
}

// The palette layer (palette_coder.h) over the four-corner mesh, when the
// image has a palette form and the layer alone is below `limit` bytes:
// `file` gets it, and `stats` its figures, only when its decode gives back
// every sample bit for bit. (The mesh and the check cost more than the
// layer: a layer that cannot fit is not taken further.)
// Whether every channel is read back as 8 or 16-bit integers, which do not
// see the last bit of a level's float.
bool integer_types(const std::vector<PixelType>& types) {
    return std::all_of(types.begin(), types.end(),
                       [](PixelType t) { return t == PixelType::UInt8 || t == PixelType::UInt16; });
}

bool palette_file(const EncodeInput& in, const EncodeParams& params, int threads, size_t limit,
                  std::vector<uint8_t>& file, EncodeStats& stats) {
    PaletteImage palette;
    if (!make_palette_image(*in.image, palette)) return false;
    std::vector<uint8_t> body;
    // (An image read back as integers is exact when its levels are.)
    const std::vector<PixelType> types = channel_types_of(in);
    const bool integer = integer_types(types);
    const int version = encode_palette(palette, body, integer, kPaletteMixedVersion, nullptr, limit);
    if (version == 0 || body.size() >= limit) return false;
    std::vector<uint8_t> mesh;
    if (!four_corner_file(in, params, threads, mesh, &stats)) return false;
    file = with_palette_chunk(mesh, body, version);
    Image back;
    FileInfo info;
    const Image& img = *in.image;
    if (!decode(file.data(), file.size(), back, info, nullptr, threads) || back.data.size() != img.data.size())
        return false;
    if (integer) {
        // Every sample the same level of its channel's type.
        const size_t plane = size_t(img.width) * size_t(img.height);
        for (int c = 0; c < img.channels; ++c) {
            const double levels = types[size_t(c)] == PixelType::UInt8 ? 255.0 : 65535.0;
            for (size_t i = 0; i < plane; ++i)
                if (std::lround(double(back.plane(c)[i]) * levels) != std::lround(double(img.plane(c)[i]) * levels))
                    return false;
        }
    } else if (std::memcmp(back.data.data(), img.data.data(), img.data.size() * sizeof(float)) != 0) {
        return false;
    }
    stats.bytes = file.size();
    stats.psnr = 99.0;  // (every sample as it was: the convention for exact)
    stats.texture_bits = 0;
    stats.palette_bits = body.size() * 8;
    return true;
}

// The reduced palette (reduced_palette.h): an image of at most
// kReducedPaletteColours distinct pixels whose kMaxPaletteColours most
// frequent cover kReducedPaletteCover of it and whose kReducedPaletteCore
// most frequent cover kReducedPaletteCoreShare (a drawing, a chart, an
// icon: a few flat colours and their anti-aliased mixes) as the palette
// layer of K colours (its K most frequent, moved by Lloyd's iterations;
// levels of its type for an integer image), the largest K of
// kReducedPaletteSizes whose file fits `budget`, over the four-corner mesh.
// `file` and `stats` get it; false when none fits or the image is not one.
constexpr size_t kReducedPaletteColours = 16384;
constexpr double kReducedPaletteCover = 0.8;
// Where the layer won (plot, pic5, horse; the held-out chart, icon, line
// art, pie and cartoon) 16 colours hold 0.956 to 0.991 of the pixels;
// where the mesh won at every rate (logo, pic6, smarties, aloe_depth) 0.52
// to 0.73, on grey photographs 0.16 to 0.82 (moon): their trials, up to a
// hundred codings of the labels, are skipped (camera upscaled to 4096²,
// with a fifth of its blocks flat, spent four minutes in them).
constexpr int kReducedPaletteCore = 16;
constexpr double kReducedPaletteCoreShare = 0.9;
constexpr int kReducedPaletteSizes[] = {256, 181, 128, 90, 64, 45, 32, 23, 16, 11, 8, 6, 4, 3, 2};
// The rate-distortion choice of labels: tried for this many sizes above the
// largest that fits without it, at every lambda (squared error per bit,
// values in [0, 1] summed over the channels) from min to max in steps of √2
// (a grid first: neither the size nor the PSNR is monotone in lambda), then
// this many bisections below the least that fits.
constexpr size_t kReducedPaletteChoiceSizes = 3;
constexpr double kReducedPaletteLambdaMin = 1e-4, kReducedPaletteLambdaMax = 0.013;
constexpr double kReducedPaletteLambdaStep = 1.4142135623730951;
constexpr int kReducedPaletteLambdaRefinements = 3;

// The reduced palette's colour tests: whether the image is a drawing's few
// colours and their shades (`counts` gets them).
bool drawing_colours(const EncodeInput& in, ColourCounts& counts) {
    return count_colours(*in.image, kReducedPaletteColours, counts) &&
           covered_share(counts, kMaxPaletteColours) >= kReducedPaletteCover &&
           covered_share(counts, kReducedPaletteCore) >= kReducedPaletteCoreShare;
}

bool drawing_colours(const EncodeInput& in) {
    ColourCounts counts;
    return drawing_colours(in, counts);
}

bool reduced_palette_file(const EncodeInput& in, const EncodeParams& params, int threads, size_t budget,
                          std::vector<uint8_t>& file, EncodeStats& stats) {
    const Image& img = *in.image;
    ColourCounts counts;
    if (!drawing_colours(in, counts)) return false;
    std::vector<uint8_t> mesh;
    EncodeStats mesh_stats;
    if (!four_corner_file(in, params, threads, mesh, &mesh_stats) || mesh.size() >= budget) return false;
    const std::vector<PixelType> types = channel_types_of(in);
    const bool integer = integer_types(types);
    const bool all_8bit =
        std::all_of(types.begin(), types.end(), [](PixelType t) { return t == PixelType::UInt8; });
    const int levels = !integer ? 0 : all_8bit ? 255 : 65535;
    // A palette of K colours as a file: empty when it does not fit.
    struct Trial {
        std::vector<uint8_t> file;
        size_t body = 0;
        double psnr = -1;
    };
    auto trial = [&](const PaletteImage& p, double lambda, bool frozen) {
        Trial t;
        const LabelChoice choice{&img, lambda, frozen};
        std::vector<uint8_t> body;
        const size_t room = budget - mesh.size();  // (mesh.size() < budget)
        const int version =
            encode_palette(p, body, integer, kPaletteMixedVersion, lambda > 0 ? &choice : nullptr, room);
        if (version == 0 || mesh.size() + body.size() + 8 > budget) return t;
        std::vector<uint8_t> f = with_palette_chunk(mesh, body, version);
        if (f.size() > budget) return t;
        t.file = std::move(f);
        t.body = body.size();
        t.psnr = file_psnr(t.file, in);
        return t;
    };
    // The sizes below the image's colour count (one that holds them all is
    // palette_file's exact layer), each palette made once.
    const size_t n = std::size(kReducedPaletteSizes);
    size_t first = 0;
    while (first < n && size_t(kReducedPaletteSizes[first]) >= counts.size()) ++first;
    if (first == n) return false;
    std::vector<std::unique_ptr<PaletteImage>> palettes(n);
    auto palette_of = [&](size_t i) -> const PaletteImage& {
        if (!palettes[i])
            palettes[i] = std::make_unique<PaletteImage>(
                reduced_palette(counts, img.width, img.height, kReducedPaletteSizes[i], levels));
        return *palettes[i];
    };
    Trial best;
    auto keep = [&](Trial&& t) {
        if (!t.file.empty() && t.psnr > best.psnr) best = std::move(t);
    };
    // The largest size whose nearest-colour labels fit, by bisection (a
    // body grows with K).
    size_t lo = first, hi = n;  // sizes before lo do not fit; hi fits (or is n)
    while (lo < hi) {
        const size_t mid = lo + (hi - lo) / 2;
        Trial t = trial(palette_of(mid), 0.0, false);
        if (t.file.empty()) {
            lo = mid + 1;
        } else {
            keep(std::move(t));
            hi = mid;
        }
    }
    // The sizes above it under the rate-distortion choice of labels, each
    // pricing: more colours with some shades given to a neighbour's may
    // beat fewer.
    for (size_t up = 1; up <= kReducedPaletteChoiceSizes && hi >= first + up; ++up) {
        const PaletteImage& p = palette_of(hi - up);
        for (bool frozen : {false, true}) {
            // The grid, then between the least lambda that fits and the one
            // below it a bisection on its logarithm (the file then fills
            // the budget).
            double fits = 0, below = 0;
            for (double lambda = kReducedPaletteLambdaMin; lambda <= kReducedPaletteLambdaMax;
                 lambda *= kReducedPaletteLambdaStep) {
                Trial t = trial(p, lambda, frozen);
                if (t.file.empty()) {
                    below = lambda;
                    continue;
                }
                if (fits == 0) fits = lambda;
                keep(std::move(t));
            }
            if (fits == 0 || below == 0 || below > fits) continue;
            for (int step = 0; step < kReducedPaletteLambdaRefinements; ++step) {
                const double mid = std::sqrt(fits * below);
                Trial t = trial(p, mid, frozen);
                if (t.file.empty()) {
                    below = mid;
                } else {
                    fits = mid;
                    keep(std::move(t));
                }
            }
        }
    }
    if (best.file.empty()) return false;
    stats = mesh_stats;
    stats.bytes = best.file.size();
    stats.psnr = best.psnr;
    stats.texture_bits = 0;
    stats.palette_bits = best.body * 8;
    file = std::move(best.file);
    return true;
}

// The drawing shortcut (docs/ENCODER.md): under a rate, a drawing whose
// reduced palette file (made before the search) reaches kDrawingFloor and
// beats effort 1's mesh by kDrawingMargin is that file, without the search
// (ten to thirty times the trial's time). Where the palette wins it leads
// effort 1 by 15-41 dB at or above the floor (pic5, plot, horse, the
// held-out drawings); the search's largest gain over effort 1 measured on a
// drawing is 15.6 dB (the held-out icon at 0.05 bpp, where it beats the
// palette's 36.7 dB), but below the floor (there the search runs as before).
// Returns true when the encode is decided (or the callback stopped it).
constexpr double kDrawingMargin = 12.0;
constexpr double kDrawingFloor = 40.0;

bool drawing_shortcut(const EncodeInput& in, const EncodeParams& params, int threads, ProgressMeter* progress,
                      double palette_psnr) {
    if (palette_psnr < kDrawingFloor) return false;
    EncodeParams fast = params;
    fast.effort = 1;
    if (progress) progress->set_stage(0.0f, kShortcutProgressShare);
    std::vector<uint8_t> file;
    EncodeStats st;
    const bool made = bool(encode_auto(in, fast, threads, progress, file, &st));
    if (progress && progress->stopped()) return true;
    const bool drawing = made && palette_psnr > file_psnr(file, in) + kDrawingMargin;
    if (progress) {
        if (drawing) progress->set_stage(0.0f, 1.0f);
        else progress->set_stage(kShortcutProgressShare, 1.0f - kShortcutProgressShare);
    }
    return drawing;
}

// Under a quality: the layer over four corners at the coarsest step that
// reaches the quality's floor, kept when it ranks above the mesh's file (in
// the window and smaller, or in it where the mesh's is not).
Status try_texture_for_quality(const EncodeInput& in, const EncodeParams& params, int threads,
                               ProgressMeter* progress, std::vector<uint8_t>& out, EncodeStats* stats) {
    const int q = std::min(params.quality, 100);
    const double floor_psnr = quality_psnr(q), ceiling = q >= 100 ? 1e9 : quality_psnr(q + 1);
    auto rank = [&](double p) { return p < floor_psnr ? 2 : p >= ceiling ? 1 : 0; };
    const double mesh_psnr = file_psnr(out, in);
    if (mesh_psnr >= 99.0 || (progress && progress->stopped())) return Status::success();
    std::vector<uint8_t> file;
    EncodeStats st;
    TextureTrial t;
    const bool made = four_corner_file(in, params, threads, file, &st) &&
                      add_texture_layer_for_quality(file, in, floor_psnr, t);
    if (progress) progress->unit_done();
    if (!made) return Status::success();
    const int rt = rank(t.psnr), rm = rank(mesh_psnr);
    if (rt > rm || (rt == rm && (rt == 2 || t.file.size() >= out.size()))) return Status::success();
    out = std::move(t.file);
    if (stats) {
        *stats = std::move(st);
        stats->bytes = out.size();
        stats->psnr = t.psnr;
        stats->texture_bits = t.texture_bytes * 8;
    }
    return Status::success();
}

Status encode_file(const EncodeInput& in, const EncodeParams& requested, std::vector<uint8_t>& out,
                   EncodeStats* stats) {
    EncodeParams params;
    Status s = validate_request(in, requested, params);
    if (!s) return s;
    try {
        const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
        const int threads = params.threads > 0 ? params.threads : int(hw);
        std::unique_ptr<ProgressMeter> progress;
        if (params.progress) progress = std::make_unique<ProgressMeter>(params.progress);
        if (params.mesh != MeshMode::Auto) {
            if (progress) progress->start(1);
            CandidateOptions o;
            o.inner_threads = threads;
            o.progress = progress.get();
            CandidateEncoder enc(in, params, o);
            s = enc.encode(out, stats);
        } else {
            Candidate picked{};
            const bool by_quality = params.target_bpp <= 0 && params.quality > 0;
            const bool texture = params.texture && params.vertices <= 0;
            const bool palette = params.palette && params.vertices <= 0 && !by_quality;
            // Under a rate an exact palette file that fits ends the encode
            // before it starts: nothing can beat it. So does one within the
            // default's budget (no rate, quality or vertex count): the
            // search would fill that budget, and at best be exact too
            // (phantom at the default in 0.5 s instead of 12.7).
            const size_t budget = params.target_bpp > 0 ? byte_budget(in, params) : SIZE_MAX;
            // (Without a rate the exact file is kept within the default's
            // budget or no larger than the search's, which fills that
            // budget: a body twice past it is stopped, not finished — a
            // grey photograph's exact labels, at 4096² a second.)
            const size_t exact_limit = params.target_bpp > 0 ? budget : 2 * byte_budget(in, params);
            std::vector<uint8_t> exact;
            EncodeStats exact_stats;
            const bool have_exact = palette && palette_file(in, params, threads, exact_limit, exact, exact_stats);
            const bool by_default = params.target_bpp <= 0 && !by_quality && params.vertices <= 0;
            if (have_exact && (params.target_bpp > 0 ? exact.size() <= budget
                                                     : by_default && exact.size() <= byte_budget(in, params))) {
                out = std::move(exact);
                if (stats) *stats = std::move(exact_stats);
                if (progress) {
                    progress->start(1);
                    progress->finish();
                }
                return Status::success();
            }
            if (texture && progress) progress->reserve_units(by_quality ? 1 : kTextureUnits);
            // (Effort 3 asked for by name is the whole search, always.)
            const bool shortcuts = !by_quality && requested.effort != 3;
            // The photograph trial: an image with few flat blocks, or a huge
            // one that is not a drawing, at a wider margin.
            const bool few_flat = flat_block_share(*in.image) < kPhotographFlatShare;
            const bool photograph_tried =
                shortcuts && texture &&
                (few_flat || (int64_t(in.image->width) * in.image->height > kHugeImagePixels && !drawing_colours(in)));
            const bool shortcut =
                photograph_tried && photograph_shortcut(in, params, threads, progress.get(), out, stats,
                                                        few_flat ? kPhotographMargin : kLargePhotographMargin);
            // Under a rate, a drawing's reduced palette, before the search:
            // taken where it beats the search, or where it leads effort 1's
            // mesh so far that no search is run (the drawing shortcut; not
            // after the photograph trial, whose share of the bar it would take).
            std::vector<uint8_t> reduced;
            EncodeStats reduced_stats;
            const bool have_reduced = palette && !shortcut && params.target_bpp > 0 &&
                                      !(progress && progress->stopped()) &&
                                      reduced_palette_file(in, params, threads, budget, reduced, reduced_stats);
            const bool drawing = have_reduced && shortcuts && !photograph_tried &&
                                 drawing_shortcut(in, params, threads, progress.get(), reduced_stats.psnr);
            if (!shortcut && !drawing) {
                s = encode_auto(in, params, threads, progress.get(), out, stats, &picked);
                if (s && texture && !(progress && progress->stopped()))
                    s = by_quality ? try_texture_for_quality(in, params, threads, progress.get(), out, stats)
                                   : try_texture(in, params, picked, threads, progress.get(), out, stats);
            }
            // Without a rate the search's file is the size to meet.
            if (s && have_exact && params.target_bpp <= 0 && exact.size() <= out.size()) {
                out = std::move(exact);
                if (stats) *stats = std::move(exact_stats);
            }
            if (s && have_reduced && (drawing || reduced_stats.psnr > (stats ? stats->psnr : file_psnr(out, in)))) {
                out = std::move(reduced);
                if (stats) *stats = std::move(reduced_stats);
            }
        }
        if (progress && progress->stopped()) {
            out.clear();
            return Status::failure("gtri: the encode was stopped");
        }
        if (s && progress) progress->finish();
        return s;
    } catch (const std::bad_alloc&) {
        return Status::failure("gtri: out of memory while encoding");
    } catch (const std::exception& e) {
        return Status::failure(std::string("gtri: encoder error: ") + e.what());
    }
}

}  // namespace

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

}  // namespace gtri
