// One candidate of the encoder: one mesh mode with its settings, from the
// image to the best file it finds for the request (a vertex count, a
// quality, a rate or the default), and that file's statistics. It owns the
// candidate's stages: the samples and fits (fit_builder), the trials
// (trial_coder) and the searches (candidate_search). `auto` runs several
// and keeps the best (candidate_plan.h, encoder.cpp).
#pragma once
#include <cstdint>
#include <vector>

#include "enc/candidate_search.h"
#include "enc/candidate_setup.h"
#include "enc/fit_builder.h"
#include "enc/trial_coder.h"

namespace gtri {

class CandidateEncoder {
public:
    CandidateEncoder(const EncodeInput& in, const EncodeParams& p, const CandidateOptions& options = {});
    CandidateEncoder(const CandidateEncoder&) = delete;
    CandidateEncoder& operator=(const CandidateEncoder&) = delete;

    // The best file for the request. defer_lines: under a rate, the line
    // stage waits for refill_lines() (`auto` runs it on its best candidates only).
    Status encode(std::vector<uint8_t>& out, EncodeStats* stats, bool defer_lines = false);
    // The line stage of a rate-controlled encode() made with defer_lines:
    // out and stats become those of the better file. Runs once.
    Status refill_lines(std::vector<uint8_t>& out, EncodeStats* stats);
    // Sharp edges on or off for the next encode(). The samples stay: the
    // farthest point samples do not depend on the edges (the error-driven
    // ones do, so only a geodesic encoder may be reused this way).
    void set_edges(bool edges);
    bool samples_independent_of_edges() const;
    // Threads for the per-triangle work from now on (the same results).
    void set_inner_threads(int threads);

private:
    // The file of trial `best` and its statistics.
    Status report(const Trial& best, std::vector<uint8_t>& out, EncodeStats* stats);

    CandidateSetup setup_;
    FitBuilder samples_;
    TrialCoder trials_;
    CandidateSearch search_;
    // Under a rate with defer_lines: the file found and its budget, until
    // refill_lines() runs the line stage on them.
    struct PendingLines {
        Trial best;
        size_t budget = 0;
        bool pending = false;
    } lines_;
};

}  // namespace gtri
