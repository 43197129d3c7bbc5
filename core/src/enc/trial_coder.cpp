#include "enc/trial_coder.h"

#include <algorithm>

#include "enc/encode_config.h"
#include "enc/quantizer.h"
#include "enc/spline_fit.h"
#include "format/antialias.h"
#include "enc/subpixel_placement.h"
#include "enc/encoder_testing.h"
#include "format/line_edges.h"
#include "format/value_snaps.h"

namespace gtri {

TrialCoder::TrialCoder(CandidateSetup& setup, FitBuilder& builder)
    : s_(setup), builder_(builder), L_(setup.layout()), planes_(setup.image->planes),
      inner_threads_(setup.inner_threads), position_shift_(setup.position_shift) {}

double TrialCoder::channel_weight(int c) const {
    if (!L_.ycocg || c > 2) return 1.0;
    return c == 1 ? 2.0 : 3.0;
}

std::shared_ptr<Fit> TrialCoder::fit(int m, FitKind kind) {
    const FitKey key{m, kind};
    if (std::shared_ptr<Fit> f = fits_.find(key)) return f;
    std::shared_ptr<Fit> f = builder_.build(m, kind);
    if (!f) return nullptr;
    fits_.insert(key, f);
    if (samples_kind(kind)) {
        // At large sizes the samples' fits of the rate search were the peak
        // (about 40 MB each at 2^24 pixels, 15 of them): only the most
        // recently used few stay, and their trials with them.
        for (FitKey oldest; fits_.oldest_samples_fit_over(fits_kept_limit(), key, oldest);) {
            fits_.erase(oldest);
            for (auto it = runs_.begin(); it != runs_.end();)
                it = it->first.count == oldest.count && it->first.kind == oldest.kind ? runs_.erase(it) : ++it;
        }
    }
    return f;
}

size_t TrialCoder::fits_kept_limit() const {
    const size_t forced = fit_cache_limit_for_tests.load();
    if (forced > 0) return forced;
    return memory_bound(int64_t(L_.grid_w) * L_.grid_h, L_.channels) ? 4 : 0;
}

void TrialCoder::forget(FitKind kind, int keep) {
    fits_.forget(kind, keep);
    for (auto it = runs_.begin(); it != runs_.end();)
        it = it->first.kind == kind && it->first.count != keep ? runs_.erase(it) : ++it;
}

void TrialCoder::drop_all() {
    fits_.clear();
    runs_.clear();
}

std::shared_ptr<const SharpSpline> TrialCoder::sharp_spline(Fit& f, uint8_t qy) {
    if (f.pruned && f.pruned_step == qy) return f.pruned;
    const std::vector<uint8_t> idx = step_indices(qy);
    const double mean_weight = f.gram.rows() > 0 ? f.gram.diagonal().mean() : 0.0;
    SharpEdgePrice price;
    for (int c = 0; c < L_.channels; ++c) {
        const double step = step_from_index(idx[size_t(c)]);
        price.step.push_back(step);
        price.lambda.push_back(rd_lambda(step, mean_weight, channel_weight(c)));
        price.weight.push_back(channel_weight(c));
    }
    price.flag_cost = kSharpFlagBits * price.lambda[0] * price.weight[0];
    auto s = std::make_shared<SharpSpline>();
    if (!prune_sharp_edges(f.mesh, f.sharp, f.coefficients, f.gram, price, *s)) return nullptr;
    if (!antialias_sharp_spline(f, *s)) return nullptr;
    f.pruned = s;
    f.pruned_step = qy;
    return s;
}

void TrialCoder::crossed_pixel_rows(const TriMesh& fine, const Wedges& wedges, const std::vector<Edge>& edges,
                                    const std::vector<uint8_t>& sharp, PixelRows& with, PixelRows& without) const {
    const std::vector<uint32_t> pixels = antialiased_pixels(fine, edges, sharp, L_.grid_w, L_.grid_h);
    with = antialias_rows(fine, wedges.corner, pixels, L_.grid_w, L_.grid_h, &without);
}

bool TrialCoder::antialias_sharp_spline(const Fit& f, SharpSpline& s) const {
    if (kWriteVersion < 9 || std::none_of(s.sharp.begin(), s.sharp.end(), [](uint8_t b) { return b != 0; })) return true;
    // The pixels the sharp edges cross, fitted as the decoder would draw
    // them anti-aliased; kept if that fit is closer to the image.
    const Wedges wedges = build_wedges(f.mesh, s.sharp);
    PixelRows with, without;
    crossed_pixel_rows(fine_mesh(f.mesh, {}), wedges, interior_edges(f.mesh), s.sharp, with, without);
    std::vector<std::vector<double>> coefficients;
    Eigen::SparseMatrix<double> gram;
    double gain = 0;
    if (!refit_with_swap(s.gram, s.coefficients, RowSwap{&without, &with}, planes_, coefficients, gram, gain))
        return false;
    if (gain <= 0) return true;
    s.antialias = true;
    s.coefficients = std::move(coefficients);
    s.gram = std::move(gram);
    return true;
}

bool TrialCoder::place_subpixel(const Fit& f, const SharpSpline& s, Payload& p,
                                std::vector<std::vector<double>>& coefficients,
                                Eigen::SparseMatrix<double>& gram) const {
    const Wedges wedges = build_wedges(f.mesh, s.sharp);
    const std::vector<Edge> edges = interior_edges(f.mesh);
    OffsetPrice price;
    const double mean_weight = s.gram.rows() > 0 ? s.gram.diagonal().mean() : 0.0;
    for (int c = 0; c < L_.channels; ++c) price.weight.push_back(channel_weight(c));
    price.bit_price = rd_lambda(step_from_index(p.step_index[0]), mean_weight, price.weight[0]) * price.weight[0];
    std::vector<Offset> offsets =
        choose_offsets(f.mesh, wedges, edges, s.sharp, s.coefficients, planes_, L_.grid_w, L_.grid_h, price);
    if (std::all_of(offsets.begin(), offsets.end(), [](const Offset& o) { return o[0] == 0 && o[1] == 0; }))
        return true;
    const TriMesh fine = fine_mesh(f.mesh, offsets);
    if (!fine_mesh_is_positive(fine)) return true;  // (placement keeps every star positive)
    const SplineSums sums = spline_sums(fine, *s_.image->moments, inner_threads_, false, kFineScale);
    PixelRows with, without;
    crossed_pixel_rows(fine, wedges, edges, s.sharp, with, without);
    const RowSwap swap{&without, &with};
    if (!fit_spline(fine, wedges, sums, L_.grid_w, L_.grid_h, planes_, coefficients, &gram, kFineScale, &swap))
        return false;
    p.offsets = std::move(offsets);
    return true;
}

bool TrialCoder::choose_lines(const Fit& f, double mean_weight, const VertexGraph& graph, int lines_level, Payload& p,
                          Trial& t) const {
    const std::vector<float> rendered = render_payload(f.mesh, p, nullptr, inner_threads_);
    LinePrice price;
    for (int c = 0; c < L_.channels; ++c) {
        price.step.push_back(step_from_index(p.step_index[size_t(c)]));
        price.weight.push_back(channel_weight(c));
    }
    price.bit_price = kLinePriceScale[lines_level - 1] * kRdoqSlope * price.step[0] * price.step[0] * mean_weight *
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
        const bool ok = write_payload_tail(p, kWriteVersion, f.mesh, *f.head, out, nullptr, &graph);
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

std::vector<uint8_t> TrialCoder::step_indices(uint8_t qy) const {
    std::vector<uint8_t> s(size_t(L_.channels), qy);
    // Chroma a quarter octave coarser (docs/ENCODER.md, "Quantisation").
    if (L_.ycocg) s[1] = s[2] = uint8_t(std::min(255, qy + 4));
    return s;
}

bool TrialCoder::run(int m, uint8_t qy, bool measure, Trial& t, FitKind kind, const TrialOptions& options) {
    // (A stopped encode fails here, within a trial of the stop.)
    if (s_.progress && s_.progress->stopped()) return false;
    const TrialKey key{m, kind, options.lines_level, options.free_snaps, options.subpixel, qy};
    auto it = runs_.find(key);
    if (it == runs_.end()) {
        TrialMemo r;
        if (!code_trial(m, qy, r.trial, r.payload, r.fit, kind, options)) return false;
        it = runs_.emplace(key, std::move(r)).first;
        if (s_.progress) s_.progress->trial_done();
    }
    TrialMemo& r = it->second;
    if (measure && !r.measured) {
        r.trial.sse = squared_error(render_payload(r.fit->mesh, r.payload, nullptr, inner_threads_), L_, *s_.in.image,
                                    channel_types_of(s_.in));
        r.measured = true;
        r.payload = Payload();
        r.fit.reset();
    }
    t = r.trial;
    return true;
}

bool TrialCoder::code_trial(int m, uint8_t qy, Trial& t, Payload& p, std::shared_ptr<Fit>& f, FitKind kind,
                        const TrialOptions& options) {
    f = fit(m, kind);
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
        p.antialias = spline->antialias;
    }
    std::vector<std::vector<double>> moved_coefficients;
    Eigen::SparseMatrix<double> moved_gram;
    p.offsets.clear();
    if (options.subpixel && spline && spline->antialias) {
        if (!place_subpixel(*f, *spline, p, moved_coefficients, moved_gram)) return false;
        if (!p.offsets.empty()) {
            coefficients = &moved_coefficients;
            gram = &moved_gram;
        }
    }
    p.values.resize(size_t(L_.channels));
    const double mean_weight = gram->rows() > 0 ? gram->diagonal().mean() : 0.0;
    p.snaps.clear();
    std::vector<double> diagonal;
    if (!s_.image->frequent.empty()) {
        p.snaps.resize(size_t(L_.channels));
        const Eigen::VectorXd d = gram->diagonal();
        diagonal.assign(d.data(), d.data() + d.size());
    }
    for (int c = 0; c < L_.channels; ++c) {
        const double step = step_from_index(p.step_index[size_t(c)]);
        const double lambda = rd_lambda(step, mean_weight, channel_weight(c));
        const Snaps* snaps = nullptr;
        if (!p.snaps.empty()) {
            // (Phi's diagonal weighs each value by its pixels, as lambda's bits.)
            p.snaps[size_t(c)] = choose_snaps(s_.image->frequent[size_t(c)], step, (*coefficients)[size_t(c)],
                                              diagonal, options.free_snaps ? 0.0 : lambda);
            snaps = &p.snaps[size_t(c)];
        }
        p.values[size_t(c)] = quantize_coefficients(*gram, *graph, (*coefficients)[size_t(c)], step, lambda, snaps);
    }
    if (std::all_of(p.snaps.begin(), p.snaps.end(), [](const Snaps& s) { return s.empty(); })) p.snaps.clear();
    std::vector<uint8_t> payload;
    const int version = kWriteVersion;
    if (!f->head) {
        // Positions and flips: coded once per mesh. (The flips turn the
        // Delaunay triangulation into f->mesh, the mesh the tail codes on.)
        auto head = std::make_shared<PayloadHead>();
        TriMesh work = f->dt;
        if (!write_payload_head(p, version, work, *head)) return false;
        f->head = std::move(head);
    }
    t.lines.clear();
    if (options.lines_level > 0 && !choose_lines(*f, mean_weight, *graph, options.lines_level, p, t))
        return false;
    if (!write_payload_tail(p, version, f->mesh, *f->head, payload, &t.bits, graph)) return false;
    t.file.clear();
    Header h = s_.header;
    h.version = uint8_t(version);
    write_container(h, s_.names, s_.in.metadata, payload, t.file);
    t.q = qy;
    t.kind = kind;
    // What a measurement needs (the render): the values, not the geometry.
    p.vertices.clear();
    p.flip_rounds = FlipRounds();
    return true;
}

}  // namespace gtri
