#include "enc/candidate_encoder.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "enc/encode_config.h"
#include "format/metadata.h"

namespace gtri {

CandidateSetup::CandidateSetup(const EncodeInput& input, const EncodeParams& p, const CandidateOptions& options)
    : in(input), params(p),
      image(options.image ? options.image : std::make_shared<const CodedImage>(input, p.snaps, p.transfer)),
      seed_cache(options.seeds), seed_divisor(options.seed_divisor), inner_threads(std::max(1, options.inner_threads)),
      corner_seeds(options.corner_seeds), structure(options.structure), progress(options.progress), position_shift(std::clamp(p.position_shift, 0, kMaxPositionShift)),
      relocation_gain(p.mesh == MeshMode::Adaptive ? kAdaptiveRelocationGain
                      : options.relocate_geodesic  ? kGeodesicRelocationGain
                                                   : -1.0) {
    const Image& img = *input.image;
    const PlaneLayout& L = image->layout;
    header.width = uint32_t(img.width);
    header.height = uint32_t(img.height);
    header.channels = uint8_t(img.channels);
    header.pixel_type = input.pixel_type;
    set_channel_types(header, input.channel_types);
    header.flags = 0;
    if (L.alpha >= 0) header.flags |= kFlagAlpha;
    if (L.ycocg) header.flags |= kFlagYCoCg;
    header.log_channels = L.log_channels;
    header.pq_channels = L.pq_channels;
    names = input.channel_names;
    if (!names.empty() && names != standard_channel_names(img.channels)) header.flags |= kFlagCustomNames;
    std::vector<uint8_t> empty;
    write_container(header, names, input.metadata, {}, empty);
    fixed_bytes = empty.size();
}

CandidateEncoder::CandidateEncoder(const EncodeInput& in, const EncodeParams& p, const CandidateOptions& options)
    : setup_(in, p, options), samples_(setup_), trials_(setup_, samples_), search_(setup_, samples_, trials_) {}

void CandidateEncoder::set_edges(bool edges) {
    setup_.params.edges = edges;
    trials_.drop_all();
}

bool CandidateEncoder::samples_independent_of_edges() const {
    return setup_.params.mesh != MeshMode::Adaptive && setup_.params.vertices == 0;
}

void CandidateEncoder::set_inner_threads(int threads) { setup_.inner_threads = std::max(1, threads); }

Status CandidateEncoder::encode(std::vector<uint8_t>& out, EncodeStats* stats, bool defer_lines) {
    const PlaneLayout& L = setup_.layout();
    const int64_t pixels = int64_t(L.grid_w) * L.grid_h;
    Trial best;
    // Line edges: in the one trial of an exact vertex count, after the
    // search under a rate, not under a quality (its search for the
    // smallest file in a PSNR window is not redone with them).
    if (setup_.params.vertices > 0) {
        int m = int(std::clamp<int64_t>(setup_.params.vertices, 4, pixels));
        samples_.sample(m);
        int q = setup_.params.quality > 0 ? setup_.params.quality : -1;
        uint8_t qy = q > 0 ? step_index_for_quality(q) : uint8_t(128);
        TrialOptions options;
        options.lines_level = setup_.params.lines ? 1 : 0;
        if (!trials_.run(std::min(m, samples_.max_vertices()), qy, true, best,
                         setup_.geodesic_meshing() ? FitKind::GeodesicExact : FitKind::SamplesDelaunay, options))
            return Status::failure("gtri: triangulation failed");
    } else if (setup_.params.target_bpp <= 0 && setup_.params.quality > 0) {
        const int q = std::min(setup_.params.quality, 100);
        const double ceiling = q >= 100 ? std::numeric_limits<double>::infinity() : quality_psnr(q + 1);
        // The vertex count a quality needs is not known beforehand:
        // samples four times as many as the last time until the floor is
        // within reach (both samplings are deterministic).
        int cap = int(std::min<int64_t>(pixels, 1024));
        if (!samples_.sampled() || !samples_independent_of_edges() || samples_.requested_samples() < cap) samples_.sample(cap);
        for (;;) {
            const CandidateSearch::QualityResult r = search_.encode_to_quality(quality_psnr(q), ceiling, best);
            if (r == CandidateSearch::QualityResult::Failed) return Status::failure("gtri: triangulation failed");
            if (r == CandidateSearch::QualityResult::Done) break;
            // (Sampled again from the start: the error-driven sampling
            // seeds with cap/16 farthest points, and continuing from the
            // smaller cap's order makes larger files.)
            cap = int(std::min<int64_t>(pixels, int64_t(cap) * 4));
            trials_.drop_all();
            samples_.sample(cap);
        }
    } else {
        const bool by_default = setup_.params.target_bpp <= 0;
        double bpp = by_default ? default_bpp(int64_t(L.width) * L.height, L.channels) : setup_.params.target_bpp;
        double bits = bpp * double(L.width) * double(L.height);
        size_t budget = size_t(std::floor(bits / 8.0));
        if (by_default) {
            std::vector<uint8_t> meta;
            write_metadata(setup_.in.metadata, kWriteVersion, meta);
            budget += meta.size();
        }
        // No file spends fewer than ~8 bits a vertex (position, value, flips):
        // more samples than bits/7 are never used.
        int cap = int(std::clamp<double>(bits / 7.0 + 16.0, 4.0, double(pixels)));
        if (!samples_.sampled() || !samples_independent_of_edges()) samples_.sample(cap);
        Status s = search_.encode_to_budget(budget, best);
        if (s) {
            lines_ = {Trial(), budget, true};
            if (!defer_lines) {
                search_.refill_lines(budget, best);
                lines_.pending = false;
            }
        }
        if (!s) {
            // Only an explicit rate is a hard limit; a quality setting on
            // a tiny image gets the smallest file there is.
            if (setup_.params.target_bpp > 0) return s;
            if (!trials_.run(4, 144, true, best, FitKind::SamplesDelaunay)) return Status::failure("gtri: triangulation failed");
        }
    }
    lines_.best = best;
    return report(best, out, stats);
}

Status CandidateEncoder::refill_lines(std::vector<uint8_t>& out, EncodeStats* stats) {
    if (!lines_.pending) return Status::success();
    lines_.pending = false;
    Trial best = lines_.best;
    if (!search_.refill_lines(lines_.budget, best)) return Status::success();
    lines_.best = best;
    return report(best, out, stats);
}

Status CandidateEncoder::report(const Trial& best, std::vector<uint8_t>& out, EncodeStats* stats) {
    out = best.file;
    if (stats) {
        // The chosen trial's fit and sharp edges (rebuilt, the same, if
        // they were let go).
        const std::shared_ptr<Fit> fit = trials_.fit(best.samples, best.kind);
        if (!fit) return Status::failure("gtri: triangulation failed");
        const std::shared_ptr<const SharpSpline> spline = fit->sharp.empty() ? nullptr : trials_.sharp_spline(*fit, best.q);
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
        const PlaneLayout& L = setup_.layout();
        double n = double(L.width) * L.height * L.channels;
        double mse = best.sse / n;
        stats->psnr = mse > 0 ? 10.0 * std::log10(1.0 / mse) : 99.0;
        stats->mesh = to_mesh_with_sharp_edges(fit->mesh, spline ? spline->sharp : fit->sharp);
        stats->mesh.line_edges = best.lines;
        stats->line_bits = best.bits.lines;
        stats->mesh_fallback = fit->fallback;
        stats->repairs = uint32_t(fit->repairs);
        stats->position_shift = setup_.position_shift;
    }
    return Status::success();
}

}  // namespace gtri
