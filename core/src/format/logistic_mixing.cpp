#include "format/logistic_mixing.h"

#include <algorithm>

namespace gtri {

namespace {

// round(4096 / (1 + e^(-(i - 16) / 2))) for i = 0 ... 32: squash at x =
// (i - 16) * 128. Part of the format: never change them.
constexpr int kSquashKnots[33] = {1,    2,    4,    6,    10,   17,   27,   45,   74,   120,  194,
                                  311,  488,  747,  1102, 1546, 2048, 2550, 2994, 3349, 3608, 3785,
                                  3902, 3976, 4022, 4051, 4069, 4079, 4086, 4090, 4092, 4094, 4095};

// The bias input: one nat.
constexpr int kBias = 256;
// The learning rate: a weight moves by stretch × error × 41 / 2^15 (in
// 1/65536 of a weight, error in 1/4096), about 0.02 in real units.
constexpr int64_t kLearn = 41;
constexpr int kLearnShift = 15;
constexpr int32_t kMaxWeight = 1 << 20;  // 16

const std::array<int16_t, 4096>& stretch_table() {
    static const std::array<int16_t, 4096> table = [] {
        std::array<int16_t, 4096> t{};
        int p = 0;
        for (int x = -kStretchLimit; x <= kStretchLimit && p < 4096; ++x)
            for (const int s = squash(x); p <= s && p < 4096; ++p) t[size_t(p)] = int16_t(x);
        for (; p < 4096; ++p) t[size_t(p)] = int16_t(kStretchLimit);
        return t;
    }();
    return table;
}

// x / 2^s rounded towards minus infinity, for either sign (spelt out: a
// right shift of a negative number is the compiler's choice before C++20).
inline int64_t floor_shift(int64_t x, int s) {
    const int64_t d = int64_t(1) << s;
    return x >= 0 ? x / d : -((-x + d - 1) / d);
}

}  // namespace

int squash(int x) {
    x = std::clamp(x, -kStretchLimit, kStretchLimit) + 2048;  // 1 ... 4095
    const int i = x >> 7, f = x & 127;
    return (kSquashKnots[i] * (128 - f) + kSquashKnots[i + 1] * f + 64) >> 7;
}

int stretch(int p) { return stretch_table()[size_t(std::clamp(p, 0, 4095))]; }

// 1 / (n + 1/2) in 1/65536 for n = 0 ... kCounterLimit: a table rather than
// a division at every update (the same integers).
constexpr std::array<int32_t, kCounterLimit + 1> kCounterRates = [] {
    std::array<int32_t, kCounterLimit + 1> r{};
    for (int n = 0; n <= kCounterLimit; ++n) r[size_t(n)] = 131072 / (2 * n + 1);
    return r;
}();

void MixCounter::update(int bit) {
    if (uses < kCounterLimit) ++uses;
    // 1 / (uses + 1/2) of the way to the bit, in 1/65536.
    const int64_t rate = kCounterRates[uses];
    const int64_t target = bit ? 65535 : 0;
    const int64_t p = int64_t(p1()) + floor_shift((target - int64_t(p1())) * rate, 16);
    p1_from_half = uint16_t(std::clamp<int64_t>(p, 0, 65535) - 32768);
}

MixPrediction mixed_prediction(const MixCounter& a, const MixCounter& b, const MixCounter& c, const MixWeights& w) {
    const std::array<int16_t, 4096>& t = stretch_table();
    MixPrediction pr;
    pr.st[0] = t[size_t(a.p12())];
    pr.st[1] = t[size_t(b.p12())];
    pr.st[2] = t[size_t(c.p12())];
    pr.st[3] = kBias;
    int64_t dot = 0;
    for (int i = 0; i < kMixInputs; ++i) dot += int64_t(w.w[size_t(i)]) * pr.st[i];
    pr.p1 = squash(int(std::clamp<int64_t>(floor_shift(dot, 16), -kStretchLimit, kStretchLimit)));
    return pr;
}

void mixed_update(MixCounter& a, MixCounter& b, MixCounter& c, MixWeights& w, const MixPrediction& pr, int bit) {
    const int64_t err = (int64_t(bit) << 12) - pr.p1;
    for (int i = 0; i < kMixInputs; ++i) {
        int32_t& wi = w.w[size_t(i)];
        wi = int32_t(std::clamp<int64_t>(wi + floor_shift(pr.st[i] * err * kLearn, kLearnShift), -kMaxWeight, kMaxWeight));
    }
    a.update(bit);
    b.update(bit);
    c.update(bit);
}

}  // namespace gtri
