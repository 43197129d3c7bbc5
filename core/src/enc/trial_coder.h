// One trial: the file of a candidate's mesh (a count of samples and a fit
// recipe) at a quantiser step, and on request its squared error as read
// back. Here the choices made per step are priced alike: the sharp edges
// that pay, the snapped levels, the line edges, the quantised values
// (rd_lambda). Trials and fits are memoised: the searches come back to the
// same (count, step) often, and a measurement usually follows the size trial
// it picks. docs/ENCODER.md, "Trials".
#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <tuple>
#include <vector>

#include "enc/candidate_setup.h"
#include "enc/fit.h"
#include "enc/fit_builder.h"
#include "format/antialias.h"
#include "format/payload.h"

namespace gtri {

struct Trial {
    std::vector<uint8_t> file;
    double sse = 0;
    int vertices = 0;  // in the file
    int samples = 0;   // sample count the trial was run with
    uint8_t q = 0;     // luma step index
    FitKind kind = FitKind::SamplesDelaunay;
    PayloadBits bits;
    std::vector<Edge> lines;  // the line edges (for the stats)
    // No mesh or fit here: the searches keep many trials, and at large sizes
    // each fit is tens of MB. TrialCoder::fit(samples, kind) gives it back.
};

// How a trial chooses beyond its mesh and step (part of its memo key).
struct TrialOptions {
    // > 0: line edges (line_edges.h) are chosen, their bits priced at
    // kLinePriceScale[lines_level - 1] times the quantiser's price.
    int lines_level = 0;
    // Snaps taken wherever they lower the error, without their bit price
    // (the small meshes of an exact image).
    bool free_snaps = false;
    // Format version 9: the vertices that end anti-aliased sharp edges
    // placed off their pixels where that pays (subpixel_placement.h).
    bool subpixel = false;
};

class TrialCoder {
public:
    // A sharp-edge flag is taken as this many bits saved.
    static constexpr double kSharpFlagBits = 2.0;
    // A line's first estimate of its flag's and each value's bits; the
    // value bits are corrected from the coded size.
    static constexpr double kLineFlagBits = 3.0, kLineValueBits = 3.0;
    // The quantiser's price of a bit overprices a line's: the budget is
    // filled again at each of these multiples of it and the best kept.
    static constexpr double kLinePriceScale[] = {0.5, 0.25};
    // Lines that leave the file below this share of the budget (where the
    // plain one was not) are not taken: the rate promise is kept.
    static constexpr double kLineRateFloor = 0.96;

    TrialCoder(CandidateSetup& setup, FitBuilder& builder);

    // The trial of the first m samples' mesh by `kind` at step index qy;
    // `measure`: with its squared error (t.sse). False if the fit failed.
    bool run(int m, uint8_t qy, bool measure, Trial& t, FitKind kind, const TrialOptions& options = {});
    // The fit of the first m samples by `kind`, cached.
    std::shared_ptr<Fit> fit(int m, FitKind kind);
    // The sharp edges of fit f that pay at step index qy (sharp_edge_rd.h).
    std::shared_ptr<const SharpSpline> sharp_spline(Fit& f, uint8_t qy);
    // Drops the fits and trials of `kind` but those of count `keep`.
    void forget(FitKind kind, int keep = -1);
    // Every fit and trial (the samples or the edges setting changed).
    void drop_all();

private:
    bool code_trial(int m, uint8_t qy, Trial& t, Payload& p, std::shared_ptr<Fit>& f, FitKind kind,
                    const TrialOptions& options);
    // The line edges of trial payload p (line_edges.h), priced like the
    // quantiser's bits: on the decoder's planes without lines, every interior
    // edge whose line removes more error than its bits cost. The bits a line
    // costs depend on how many there are (the flags' and values' models
    // learn), so the estimate is corrected once from the coded size, and the
    // set is kept only if its coded bits pay for it (else no line at all).
    bool choose_lines(const Fit& f, double mean_weight, const VertexGraph& graph, int lines_level, Payload& p,
                      Trial& t) const;
    // The pixels `sharp` crosses on fine mesh `fine` (antialias.h): their
    // rows anti-aliased and sampled at their centres.
    void crossed_pixel_rows(const TriMesh& fine, const Wedges& wedges, const std::vector<Edge>& edges,
                            const std::vector<uint8_t>& sharp, PixelRows& with, PixelRows& without) const;
    // Format version 9: s refitted for anti-aliased sharp edges where that
    // fits the image better (s.antialias then). False if the refit fails.
    bool antialias_sharp_spline(const Fit& f, SharpSpline& s) const;
    // The sub-pixel offsets for spline s of fit f at step indices `steps`
    // (into p.offsets), and the fit on the moved mesh (into coefficients and
    // gram). False if the fit fails; p.offsets empty if none pays.
    bool place_subpixel(const Fit& f, const SharpSpline& s, Payload& p, std::vector<std::vector<double>>& coefficients,
                        Eigen::SparseMatrix<double>& gram) const;
    std::vector<uint8_t> step_indices(uint8_t qy) const;
    // How much a coded channel's squared error weighs in the image's: the
    // inverse YCoCg transform sums Y three times, Co twice, Cg three times.
    double channel_weight(int c) const;
    size_t fits_kept_limit() const;

    struct TrialKey {
        int count;
        FitKind kind;
        int lines_level;
        bool free_snaps;
        bool subpixel;
        uint8_t step;
        bool operator<(const TrialKey& o) const {
            return std::make_tuple(count, int(kind), lines_level, free_snaps, subpixel, step) <
                   std::make_tuple(o.count, int(o.kind), o.lines_level, o.free_snaps, o.subpixel, o.step);
        }
    };
    struct TrialMemo {
        Trial trial;
        Payload payload;           // the values, until measured
        std::shared_ptr<Fit> fit;  // the mesh, until measured
        bool measured = false;
    };

    CandidateSetup& s_;
    FitBuilder& builder_;
    const PlaneLayout& L_;
    const std::vector<const float*>& planes_;
    const int& inner_threads_;
    const int position_shift_;
    FitCache fits_;
    std::map<TrialKey, TrialMemo> runs_;
};

}  // namespace gtri
