// The rate search of a candidate (candidate_search.h): the step climbed, each step's
// count filling the budget, the meshing proper at the step found, the line
// stage and the shrink of an exact file. docs/ENCODER.md, "Rate search".
#include <cmath>
#include <iterator>
#include <map>

#include "enc/candidate_search.h"
#include "enc/encode_config.h"
#include "format/metadata.h"
#include "enc/step_search.h"

namespace gtri {

CandidateSearch::CandidateSearch(CandidateSetup& setup, FitBuilder& samples, TrialCoder& trials)
    : s_(setup), samples_(samples), trials_(trials), params_(setup.params), L_(setup.layout()) {}

bool CandidateSearch::fill_budget(size_t budget, uint8_t qy, Trial& best, FitKind kind, int guess, bool on_grid,
                                  const TrialOptions& options) {
    const double overhead = double(s_.fixed_bytes) + 16.0;
    const int top = on_grid ? grid_floor(samples_.max_vertices()) : samples_.max_vertices();
    auto snap = [&](int m) { return on_grid ? grid_floor(std::clamp(m, 4, top)) : std::clamp(m, 4, top); };
    int lo = 0, hi = top + 1;  // largest known to fit, smallest known not to
    Trial t;
    int m = snap(guess);
    int prev_m = -1;  // the trial before m, for the secant
    double prev_size = 0;
    for (int iter = 0; iter < 16; ++iter) {
        if (!trials_.run(m, qy, false, t, kind, options)) return false;
        const double size = double(t.file.size());
        if (t.file.size() <= budget) {
            lo = std::max(lo, m);
            if (size >= 0.985 * double(budget) || m == top) break;
        } else {
            hi = std::min(hi, m);
        }
        // A geodesic mesh is not shared by other steps' searches: only
        // the best so far stays (at large sizes each is tens of MB).
        if (kind == FitKind::Geodesic) trials_.forget(kind, lo);
        // Close enough to a count known not to fit (top + 1 is not known:
        // the samples ran out, so top itself is the one to try).
        if (on_grid ? lo > 0 && grid_next(lo) >= hi : hi <= top && hi - lo <= std::max(1, lo / 128)) break;
        double next_count = std::floor(double(m) * (double(budget) - overhead) / std::max(1.0, size - overhead) * 0.995);
        // Efforts 1 and 3, from the second trial on: the line through
        // the last two, aimed just below the budget. The size is not
        // proportional to the count, so the proportional step creeps up
        // from below (docs/ENCODER.md, "Rate search").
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
        if (!trials_.run(4, qy, false, t, kind, options) || t.file.size() > budget) return false;
        lo = 4;
    }
    return trials_.run(lo, qy, true, best, kind, options);
}

Status CandidateSearch::encode_to_budget(size_t budget, Trial& best) {
    // Hill-climb on the step index; each step's vertex count fills the budget.
    std::map<int, Trial> tried;
    int guess = int(double(budget) * 8.0 / 12.0);
    // The fastest effort climbs on fits without the data-dependent flips
    // (a third of a fit's cost), then fills the budget at the step found
    // with the full fits.
    const FitKind climb_kind =
        params_.mesh == MeshMode::Adaptive && params_.effort <= 1 ? FitKind::SamplesPlain : FitKind::SamplesDelaunay;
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
        size_t min_bytes = trials_.run(4, 255, false, smallest, FitKind::SamplesDelaunay) ? smallest.file.size() : 0;
        std::vector<uint8_t> meta;
        write_metadata(s_.in.metadata, kWriteVersion, meta);
        return Status::failure("gtri: the requested rate (" + std::to_string(budget) +
                               " bytes) is below the smallest file this image can have (" +
                               std::to_string(min_bytes) + " bytes, " + std::to_string(meta.size()) +
                               " of them metadata)" +
                               (meta.empty() ? std::string()
                                             : std::string("; oiiotool's --nosoftwareattrib or --eraseattrib drops "
                                                           "metadata")));
    }
    cur = climb_steps(q, cur, {16, 8, 4}, eval, [](const Trial* a, const Trial* b) { return a->sse < b->sse; },
                      [] { return false; });
    best = *cur;
    tried.clear();
    if (climb_kind == FitKind::SamplesPlain) trials_.forget(FitKind::SamplesPlain);
    // The geodesic meshes come next: the samples' meshes and their trials
    // go first (with the geodesic engine alive, they were the peak).
    if (s_.geodesic_meshing()) trials_.forget(FitKind::SamplesDelaunay);
    {
        // The search ran on the samples' Delaunay meshes (cheap) and on
        // the grid of counts. Now the meshing proper at the chosen step
        // (repairs and flips cost bits, so the sample count can only come
        // down), or the samples' mesh with the count filled off the grid.
        Trial g;
        if (s_.geodesic_meshing() && fill_budget(budget, best.q, g, FitKind::Geodesic, best.samples)) {
            best = std::move(g);
        } else if (fill_budget(budget, best.q, g, FitKind::SamplesDelaunay, final_fill_guess(best.samples, climb_kind)) &&
                   (g.sse <= best.sse || climb_kind == FitKind::SamplesPlain)) {
            best = std::move(g);
        }
    }
    shrink_if_exact(best);
    return Status::success();
}

// Where the fill with the samples' full fits starts from the count the
// step search found. After a search on the plain fits (the adaptive
// mesh at the fastest effort) the flips and the moved vertices cost
// bits, so kFastFinalFillGuess lower, saving one full fit of three;
// otherwise the search's own trial, already made.
int CandidateSearch::final_fill_guess(int samples, FitKind climb_kind) {
    return climb_kind == FitKind::SamplesPlain ? int(double(samples) * kFastFinalFillGuess) : samples;
}

// The small meshes take every snap that lowers their error: a flat
// colour the full budget's many values reached through snaps, a few
// values reach only through theirs, which the bit price would refuse.
void CandidateSearch::shrink_if_exact(Trial& best) {
    const double n = double(L_.width) * L_.height * L_.channels;
    if (best.sse > 1e-5 * n) return;
    for (int m = 4; m < best.samples; m *= 4) {
        Trial t;
        TrialOptions options;
        options.free_snaps = !s_.image->frequent.empty();
        const bool ok = trials_.run(m, best.q, true, t, FitKind::SamplesDelaunay, options);
        if (!ok) return;
        if (t.sse <= best.sse * 1.001 + kExactMse * n && t.file.size() < best.file.size()) {
            best = std::move(t);
            return;
        }
    }
}

// Line edges last, on the mesh and step the search chose: the budget
// filled again with them from its vertex count, kept if better. (In the
// search itself they make the rate search wander: docs/ENCODER.md, "Line
// edges".) True if `best` changed.
bool CandidateSearch::refill_lines(size_t budget, Trial& best) {
    const double samples_n = double(L_.width) * L_.height * L_.channels;
    if (!params_.lines || best.sse <= kExactMse * samples_n) return false;  // (an exact fit needs none)
    bool changed_by_subpixel = false;
    // Sub-pixel vertices first (format version 9): the fill again with
    // them, kept if better; the lines then on whichever won.
    TrialOptions base;
    {
        TrialOptions options;
        options.subpixel = true;
        Trial with;
        // One trial on the chosen mesh, fewer samples only if the offsets'
        // bits overflow the budget (each trial places every vertex anew).
        bool ok = false;
        int m = best.samples;
        const double overhead = double(s_.fixed_bytes) + 16.0;
        for (int attempt = 0; attempt < 3 && m >= 4; ++attempt) {
            if (!trials_.run(m, best.q, false, with, best.kind, options)) break;
            if (with.file.size() <= budget) {
                ok = trials_.run(m, best.q, true, with, best.kind, options);
                break;
            }
            const int next = int(double(m) * (double(budget) - overhead) / std::max(1.0, double(with.file.size()) - overhead));
            m = std::min(m - 1, next);
        }
        if (ok && with.sse < best.sse &&
            double(with.file.size()) >= std::min(double(best.file.size()), TrialCoder::kLineRateFloor * double(budget))) {
            best = std::move(with);
            base = options;
            changed_by_subpixel = true;
        }
    }
    const Trial without = best;
    // Each price is a fill of its own (new fits): the two that win most
    // often, and none at effort 1, for its time.
    const int levels = params_.effort >= 2 ? int(std::size(TrialCoder::kLinePriceScale)) : 0;
    bool changed = changed_by_subpixel;
    for (int level = 1; level <= levels; ++level) {
        TrialOptions options = base;
        options.lines_level = level;
        Trial with;
        const bool ok = fill_budget(budget, without.q, with, without.kind, without.samples, false, options);
        // (Kept within the rate promise: lines that leave the file below
        // 96 % of the budget, where the plain one was not, are not taken;
        // phantom at 0.05 bpp ended at 0.948.)
        const double floor = std::min(double(without.file.size()), TrialCoder::kLineRateFloor * double(budget));
        if (ok && with.sse < best.sse && double(with.file.size()) >= floor) {
            best = std::move(with);
            changed = true;
        }
    }
    return changed;
}

}  // namespace gtri
