// Probability estimation by logistic mixing, for the palette layer's
// version 16 labels (docs/FORMAT.md, section L, "Mixed label models"). A
// binary decision is predicted by three adaptive counters, each in a context
// of its own, and a mixer adds their predictions in the logistic domain
// (the stretch of a probability, ln(p / (1 - p))) with weights it learns as
// it codes, so that the widest context speaks where it has seen enough and
// the narrow ones elsewhere. A counter moves by 1 / (n + 1/2) of the error at
// its n-th use, up to kCounterLimit and at that rate after: a drawing's
// statistics hold across the image, so estimates that settle beat the fast
// fixed rate of BitModel (range_coder.h) there by a quarter of the bits.
// Everything is integer arithmetic on state both sides build alike: the
// decoder reproduces the encoder's probabilities exactly on any machine.
#pragma once
#include <array>
#include <cstdint>

namespace gtri {

// The logistic domain in 1/256 of a nat, clamped to +-kStretchLimit.
constexpr int kStretchLimit = 2047;

// P(1) in 1/4096 (1 ... 4095) of x in the logistic domain: linear between
// 33 knots of 4096 / (1 + e^(-x/256)), 128 apart.
int squash(int x);
// The least x in [-kStretchLimit, kStretchLimit] whose squash is at least
// p (0 ... 4095): squash's inverse, by a table built from squash itself.
int stretch(int p);

constexpr int kCounterLimit = 30;

// An adaptive estimate of P(1) in 1/65536. Its bytes are zero in its
// initial state (P(1) = ½, no uses), so that tables of counters can start
// as zeroed memory (common/zeroed_array.h).
struct MixCounter {
    uint16_t p1_from_half = 0;  // P(1) in 1/65536, less 32768 (modulo 2^16)
    uint8_t uses = 0;
    int p1() const { return uint16_t(p1_from_half + 32768u); }
    int p12() const { return p1() < 16 ? 1 : p1() >> 4; }  // in 1/4096, 1 ... 4095
    void update(int bit);
};

// A mixer's weights in 1/65536 for three counters and a bias input.
constexpr int kMixInputs = 4;
struct MixWeights {
    std::array<int32_t, kMixInputs> w{{19661, 19661, 19661, 19661}};  // 0.3 each
};

// A decision's prediction: its inputs' stretches and P(1) in 1/4096, kept
// from the prediction to the update so that the update need not mix again.
struct MixPrediction {
    int st[kMixInputs];
    int p1;
    int p0() const { return 4096 - p1; }  // P(0) in 1/4096 (1 ... 4095), what the range coder takes
};

// The prediction from the counters of a decision's three contexts and the
// weight set its selector picked.
MixPrediction mixed_prediction(const MixCounter& a, const MixCounter& b, const MixCounter& c, const MixWeights& w);
inline int mixed_p0(const MixCounter& a, const MixCounter& b, const MixCounter& c, const MixWeights& w) {
    return mixed_prediction(a, b, c, w).p0();
}
// After coding `bit` with prediction `pr` (made from these counters and
// weights as they are): the three counters and the weights learn from it.
void mixed_update(MixCounter& a, MixCounter& b, MixCounter& c, MixWeights& w, const MixPrediction& pr, int bit);
inline void mixed_update(MixCounter& a, MixCounter& b, MixCounter& c, MixWeights& w, int bit) {
    mixed_update(a, b, c, w, mixed_prediction(a, b, c, w), bit);
}

}  // namespace gtri
