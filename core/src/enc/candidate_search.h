// The searches of one candidate over the sample count and the quantiser
// step: under a rate (rate_search.cpp: the best PSNR whose file fits the
// budget, the line edges after it, the smallest exact file) and under a
// quality (quality_search.cpp: the smallest file in the quality's PSNR
// window). docs/ENCODER.md, "Rate search" and "Quality search".
#pragma once
#include <cstddef>
#include <cstdint>

#include "enc/candidate_setup.h"
#include "enc/fit_builder.h"
#include "enc/trial_coder.h"

namespace gtri {

class CandidateSearch {
public:
    CandidateSearch(CandidateSetup& setup, FitBuilder& samples, TrialCoder& trials);

    // Under a rate: a hill-climb on the step index, each step's count
    // filling `budget` bytes, then the meshing proper (or the count off the
    // grid) at the step found, and shrink_if_exact. Fails if even the
    // smallest file is over the budget.
    Status encode_to_budget(size_t budget, Trial& best);
    // The largest sample count whose file fits `budget` bytes at step qy,
    // from `guess` (on_grid: on the grid of counts, step_search.h). File
    // size grows nearly linearly with the count, so a secant step lands
    // close in two or three trials; a bisection of the bracket takes over
    // when it does not.
    bool fill_budget(size_t budget, uint8_t qy, Trial& best, FitKind kind, int guess, bool on_grid = false,
                     const TrialOptions& options = {});
    // Line edges last, on the mesh and step the search chose. True if `best` changed.
    bool refill_lines(size_t budget, Trial& best);
    // Filling the budget is right while vertices buy accuracy. When the
    // reconstruction is already near exact (constant or planar images, PSNR
    // 50 dB and up), the smallest count that is as good is the better file.
    void shrink_if_exact(Trial& best);

    // Under a quality: the smallest file whose PSNR lies in [floor_db,
    // ceiling_db). NeedSamples: more samples may make a smaller file.
    enum class QualityResult { Done, NeedSamples, Failed };
    QualityResult encode_to_quality(double floor_db, double ceiling_db, Trial& best);

private:
    static int final_fill_guess(int samples, FitKind climb_kind);

    CandidateSetup& s_;
    FitBuilder& samples_;
    TrialCoder& trials_;
    const EncodeParams& params_;
    const PlaneLayout& L_;
};

}  // namespace gtri
