// The quality search of a candidate (candidate_search.h): the smallest file
// whose PSNR lies in the quality's window. docs/ENCODER.md, "Quality search".
#include <cmath>
#include <map>

#include "enc/candidate_search.h"
#include "enc/encode_config.h"
#include "enc/step_search.h"

namespace gtri {

// Quality: the smallest file whose decoded PSNR lies in [floor_db,
// ceiling_db) (quality_psnr(Q) and quality_psnr(Q + 1)). The floor is
// the quality asked for; the ceiling is what makes quality monotone in
// Q whatever the search finds: every file of Q lies below every file of
// Q + 1. The search: on the grid of counts, the smallest count that
// reaches the floor at each step index, a hill-climb on the step for the
// smallest file, the count refined off the grid (and the meshing proper),
// then a coarser step if the file overshoots the ceiling.
CandidateSearch::QualityResult CandidateSearch::encode_to_quality(double floor_db, double ceiling_db, Trial& best) {
    const double n = double(L_.width) * L_.height * L_.channels;
    const double sse_max = n * std::pow(10.0, -floor_db / 10.0);
    const double sse_min = std::isfinite(ceiling_db) ? n * std::pow(10.0, -ceiling_db / 10.0) : -1.0;
    auto meets = [&](const Trial& t) { return t.sse <= sse_max; };
    const int top = samples_.max_vertices();
    const int lowest = std::min(4, top);
    {
        // A constant or planar image is exact with the fewest vertices
        // at any quality: nothing smaller or better is to be found.
        Trial t;
        if (!trials_.run(lowest, kExactStepIndex, true, t, FitKind::SamplesDelaunay)) return QualityResult::Failed;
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
    auto smallest = [&](const std::vector<int>& counts, uint8_t qy, FitKind kind, long guess, Trial& out) {
        long fail = -1, meet = long(counts.size());  // largest known to fail, smallest known to meet
        auto test = [&](long i) {
            Trial t;
            if (!trials_.run(counts[size_t(i)], qy, true, t, kind)) {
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
        if (!smallest(grid, uint8_t(q), FitKind::SamplesDelaunay, guess, t)) t.file.clear();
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
        if (!trials_.run(top, uint8_t(std::max(0, q_start - 32)), true, t, FitKind::SamplesDelaunay))
            return QualityResult::Failed;
        if (!meets(t)) {
            best = std::move(t);
            return samples_.requested_samples() > top || top >= int64_t(L_.grid_w) * L_.grid_h ? QualityResult::Done
                                                                                       : QualityResult::NeedSamples;
        }
    }
    int q = q_start;
    const Trial* cur = eval(q);
    while (!cur && !error && q > 0) cur = eval(q = std::max(0, q - 8));
    if (error || !cur) return QualityResult::Failed;
    cur = climb_steps(q, cur, {16, 8, 4}, eval, better, [&] { return error; });
    if (error) return QualityResult::Failed;
    if (cur->samples >= top && samples_.requested_samples() == top && top < int64_t(L_.grid_w) * L_.grid_h)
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
        if (!s_.geodesic_meshing() && smallest(counts, qy, FitKind::SamplesDelaunay, long(counts.size()) - 1, t) &&
            t.file.size() <= best.file.size())
            best = std::move(t);
        if (s_.geodesic_meshing()) {
            // (On the grid: each count is a meshing of its own.)
            Trial g;
            const long at_best = long(std::lower_bound(grid.begin(), grid.end(), best.samples) - grid.begin());
            if (smallest(grid, qy, FitKind::Geodesic, at_best, g)) best = std::move(g);
        }
        if (error) return QualityResult::Failed;
    }
    // Over the ceiling: coarser steps at the count found, each with the
    // few more vertices it may need to reach the floor again. A file that
    // is exact with the fewest vertices there are stays (a constant or
    // planar image is not made worse to sit under a ceiling).
    const bool exact_minimum = best.sse <= kExactMse * n && best.samples <= lowest;
    if (best.sse < sse_min && !exact_minimum) {
        const FitKind kind = FitKind(best.kind);
        const int m0 = best.samples;
        bool done = false;
        for (int d = 1; d <= 32 && !done && qy + d <= 255; ++d) {
            for (int m = m0; m <= std::min(top, m0 + 8); ++m) {
                Trial t;
                if (!trials_.run(m, uint8_t(qy + d), true, t, kind)) return QualityResult::Failed;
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

}  // namespace gtri
