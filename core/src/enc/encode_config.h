// The encoder's settings in one place: the request checked (validate_request,
// as libwebp's WebPValidateConfig), the effort chosen by size, and the
// constants that steer the searches, each with the reason for its value.
// docs/ENCODER.md describes the pipeline these numbers drive and the
// measurements behind them.
#pragma once
#include <cstddef>
#include <cstdint>

#include "gtri/codec.h"

namespace gtri {

// --- Sizes -----------------------------------------------------------------
// The format holds 2^28 pixels; the encoder stops at 2^26: it needs about
// 125 bytes a pixel and tens of microseconds, so 2^26 already takes some
// 8 GB and most of an hour.
constexpr uint64_t kMaxEncodePixels = uint64_t(1) << 26;
constexpr uint64_t kMaxEncodeSamples = uint64_t(1) << 28;  // pixels x channels
// The largest sample magnitude the coder keeps (the half range); the
// encoder refuses larger values, NaN and infinities (validate_request).
constexpr float kMaxSampleMagnitude = 65504.0f;
// Above 2^19 pixels (724²) the effort chosen by size is 2: as good as 3
// there at half the time (docs/ENCODER.md, "Efforts"). The size counts a
// pixel for each group of up to four channels (channel_groups), as the
// search's time does: a 512 x 384 render of 36 passes takes effort 2 (126 s
// through oiiotool against 230 s at 3, and 43.78 against 43.75 dB).
constexpr int64_t kFullSearchPixels = int64_t(1) << 19;
// Above 2^22 pixels (2048²) memory rules: `auto` runs its candidates one at
// a time and the rate search keeps few fits.
constexpr int64_t kLargeImagePixels = int64_t(1) << 22;
// Groups of up to four channels (an RGBA image is one): the unit of the
// default budget and of memory_bound's count.
int channel_groups(int channels);
// Whether memory rules by the samples: a fit's sums and coefficients grow
// with the channels, so an image counts a pixel for each group of up to four
// (a 1024 x 768 render of 36 passes is past 2^22 by that count). Then the
// candidates run one at a time and the rate search keeps few fits, neither
// of which changes the file.
bool memory_bound(int64_t pixels, int channels);
// Above 2^23 pixels (2896², counted as for kFullSearchPixels) the effort by
// size is 1 (better there, and a tenth of the time); above 2^23 pixels of
// the image its seeds come from a quarter-resolution grid, and no vertex is
// relocated (the relocation is serial).
constexpr int64_t kHugeImagePixels = int64_t(1) << 23;

// --- What is asked for -----------------------------------------------------
// With neither a rate, a quality nor a vertex count: this rate for the
// pixels, at least kMinDefaultBytes, and the metadata on top, so a small or
// thin image is not left a handful of bytes. Both are for each group of up
// to four channels, so a render's many passes do not share one picture's
// budget (36 channels get nine times an RGBA image's bytes).
constexpr double kDefaultBpp = 0.16;
constexpr size_t kMinDefaultBytes = 512;
double default_bpp(int64_t pixels, int channels);
// Mean squared error (unit range) below which a reconstruction counts as
// exact: PSNR 90 dB, far below the 16-bit quantum.
constexpr double kExactMse = 1e-9;
// A step index fine enough that 4 vertices reproduce a constant or planar
// image exactly (step 2^-14): tried first under a quality, whose search
// would otherwise settle on a coarser step inside its PSNR window.
constexpr uint8_t kExactStepIndex = 32;
// Quality -> luma step index when the vertex count is fixed by the caller.
uint8_t step_index_for_quality(int q);

// --- The candidates of `auto` (candidate_plan.h) ---------------------------
// Below this rate `auto` also tries the geodesic mesh at alpha 1.5.
constexpr double kLowRateBpp = 0.075;
// Below this rate (under a rate) `auto` also tries its adaptive meshes and
// one geodesic mesh on the vertex lattice of every other pixel.
constexpr double kLatticeBpp = 0.15;
// The line stage runs on the best this many candidates of the search.
constexpr size_t kLineCandidates = 2;

// --- Sampling and fits (fit_builder.h) -------------------------------------
// At most this many corner points seed a geodesic candidate.
constexpr int kMaxCornerSeeds = 400;
// At most this many frequent values per channel are offered for snaps.
constexpr size_t kFrequentValues = 64;
// Vertex relocation (vertex_relocation.h) of every fit but the samples'
// plain one: cycles of relocation and refit, passes per cycle, one-pixel
// moves per vertex and pass, and the least relative gain of a move. The
// adaptive mesh's vertices sit on its worst errors and on steps, where a
// small gain would move a vertex off a region it fits exactly, so it takes
// only gains of 0.2 and more; the geodesic candidates take any gain.
constexpr int kRelocationCycles = 2;
constexpr int kRelocationPasses = 2;
constexpr int kRelocationSteps = 3;
constexpr double kAdaptiveRelocationGain = 0.2;
constexpr double kGeodesicRelocationGain = 0.0;

// --- The searches (rate_search.h, quality_search.h) ------------------------
// The rate search's first luma step index: where most searches end.
constexpr int kFirstStepIndex = 176;
// The fill of the budget: the secant's aim below the budget (efforts 1 and
// 3), as a fraction of the payload, and the fastest effort's first count
// with full fits, as a fraction of the count its step search found on the
// plain fits (whose flips and moved vertices cost bits).
constexpr double kSecantMargin = 0.002;
constexpr double kFastFinalFillGuess = 0.89;

// --- Prices (trial_coder.h) ------------------------------------------------
// The quantiser's Lagrange multiplier is kRdoqSlope · step² · (mean weight
// of a coefficient) / (channel weight): rd_lambda.
constexpr double kRdoqSlope = 0.2;
double rd_lambda(double step, double mean_weight, double channel_weight);

// The request, checked; the effort chosen by size when it is 0. The message
// names what is wrong.
Status validate_request(const EncodeInput& in, const EncodeParams& requested, EncodeParams& params);

}  // namespace gtri
