#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "format/logistic_mixing.h"
#include "format/range_coder.h"

using namespace gtri;

TEST(LogisticMixing, SquashIsTheLogisticAndStretchItsInverse) {
    // squash follows 4096 / (1 + e^(-x/256)) within the knots' interpolation
    // error, rises with x and stays in 1 ... 4095.
    int last = 0;
    for (int x = -kStretchLimit; x <= kStretchLimit; ++x) {
        const int p = squash(x);
        ASSERT_GE(p, 1);
        ASSERT_LE(p, 4095);
        ASSERT_GE(p, last) << x;
        last = p;
        EXPECT_NEAR(p, 4096.0 / (1.0 + std::exp(-x / 256.0)), 14.0) << x;
    }
    EXPECT_EQ(squash(-100000), squash(-kStretchLimit));
    EXPECT_EQ(squash(100000), squash(kStretchLimit));
    // stretch(p) is the least x whose squash reaches p.
    for (int p = 1; p < 4096; ++p) {
        const int x = stretch(p);
        ASSERT_GE(squash(x), p) << p;
        if (x > -kStretchLimit) {
            ASSERT_LT(squash(x - 1), p) << p;
        }
    }
}

TEST(LogisticMixing, CountersSettleOnTheFrequency) {
    // A counter fed a 1 with probability 0.2 ends near 0.2; its first update
    // moves two thirds of the way.
    MixCounter first;
    first.update(1);
    EXPECT_NEAR(first.p1() / 65536.0, 0.5 + 0.5 * 2.0 / 3.0, 1e-3);
    std::mt19937 rng(3);
    std::bernoulli_distribution one(0.2);
    MixCounter c;
    double mean = 0;
    for (int i = 0; i < 20000; ++i) {
        c.update(one(rng));
        if (i >= 10000) mean += c.p1() / 65536.0 / 10000;
    }
    EXPECT_NEAR(mean, 0.2, 0.02);
    // Pinned at either end, the 12-bit estimate stays a probability the range coder takes.
    MixCounter zero, all;
    for (int i = 0; i < 1000; ++i) {
        zero.update(0);
        all.update(1);
    }
    EXPECT_GE(zero.p12(), 1);
    EXPECT_LE(all.p12(), 4095);
}

TEST(LogisticMixing, TheMixerLearnsWhichInputToTrust) {
    // One input in a context that predicts the bit, two that see noise: the
    // mixed code length comes near the informative context's and well
    // under a fixed 1/2; the decoder, mixing alike, reads every bit back.
    const int n = 20000;
    std::vector<int> ctx(n), bit(n), noise(n);
    std::mt19937 rng(11);
    for (int i = 0; i < n; ++i) {
        ctx[size_t(i)] = int(rng() % 8);
        bit[size_t(i)] = (rng() % 100) < (ctx[size_t(i)] < 4 ? 5u : 95u);
        noise[size_t(i)] = int(rng() % 64);
    }
    // Both sides' models, and a pass over the bits with `code(p0, i)`
    // coding (or decoding) bit i at P(0) = p0 and returning it.
    auto pass = [&](auto&& code) {
        std::vector<MixCounter> good(8), noise1(1), noise2(64);
        MixWeights w;
        for (int i = 0; i < n; ++i) {
            MixCounter& a = good[size_t(ctx[size_t(i)])];
            MixCounter& c = noise2[size_t(noise[size_t(i)])];
            const int got = code(uint32_t(mixed_p0(a, noise1[0], c, w)), i);
            mixed_update(a, noise1[0], c, w, got);
        }
    };
    std::vector<uint8_t> buf;
    {
        RangeEncoder enc(buf);
        pass([&](uint32_t p0, int i) {
            enc.encode_p0(p0, bit[size_t(i)]);
            return bit[size_t(i)];
        });
        enc.finish();
    }
    const double entropy = -(0.05 * std::log2(0.05) + 0.95 * std::log2(0.95)) * n / 8;  // bytes
    EXPECT_LT(double(buf.size()), entropy * 1.15) << buf.size() << " against " << entropy;
    RangeDecoder dec(buf.data(), buf.size());
    int wrong = 0;
    pass([&](uint32_t p0, int i) {
        const int got = dec.decode_p0(p0);
        wrong += got != bit[size_t(i)];
        return got;
    });
    EXPECT_EQ(wrong, 0);
    EXPECT_FALSE(dec.overrun());
}
