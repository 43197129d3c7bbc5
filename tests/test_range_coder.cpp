#include <gtest/gtest.h>

#include <random>

#include "format/range_coder.h"

using namespace gtri;

TEST(RangeCoder, RandomBitsAndIntegersRoundTrip) {
    std::mt19937 rng(1234);
    for (int trial = 0; trial < 20; ++trial) {
        const int n = 1 + int(rng() % 5000);
        std::vector<int> kind(static_cast<size_t>(n)), bits(static_cast<size_t>(n));
        std::vector<int64_t> vals(static_cast<size_t>(n));
        std::bernoulli_distribution skew(0.1 + 0.04 * trial);
        std::geometric_distribution<int> geo(0.05);
        for (int i = 0; i < n; ++i) {
            kind[size_t(i)] = int(rng() % 4);
            bits[size_t(i)] = skew(rng);
            int64_t g = geo(rng);
            vals[size_t(i)] = kind[size_t(i)] == 3 ? (rng() & 1 ? g : -g) : (kind[size_t(i)] == 2 ? int64_t(rng() % 1000000) : g);
        }
        std::vector<uint8_t> buf;
        {
            RangeEncoder enc(buf);
            BitModel b[3];
            UIntModel u;
            SIntModel s;
            for (int i = 0; i < n; ++i) {
                switch (kind[size_t(i)]) {
                case 0: enc.encode(b[i % 3], bits[size_t(i)]); break;
                case 1: enc.encode_direct(uint32_t(vals[size_t(i)] & 0x3FF), 10); break;
                case 2: encode_uint(enc, u, uint32_t(vals[size_t(i)])); break;
                case 3: encode_sint(enc, s, int32_t(vals[size_t(i)])); break;
                }
            }
            enc.finish();
        }
        RangeDecoder dec(buf.data(), buf.size());
        BitModel b[3];
        UIntModel u;
        SIntModel s;
        for (int i = 0; i < n; ++i) {
            switch (kind[size_t(i)]) {
            case 0: ASSERT_EQ(dec.decode(b[i % 3]), bits[size_t(i)]) << "symbol " << i; break;
            case 1: ASSERT_EQ(dec.decode_direct(10), uint32_t(vals[size_t(i)] & 0x3FF)); break;
            case 2: {
                uint32_t v;
                ASSERT_TRUE(decode_uint(dec, u, v));
                ASSERT_EQ(v, uint32_t(vals[size_t(i)]));
                break;
            }
            case 3: {
                int32_t v;
                ASSERT_TRUE(decode_sint(dec, s, v));
                ASSERT_EQ(v, int32_t(vals[size_t(i)]));
                break;
            }
            }
        }
        EXPECT_FALSE(dec.overrun());
    }
}

TEST(RangeCoder, SkewedBitsCompressNearEntropy) {
    std::mt19937 rng(7);
    std::bernoulli_distribution p(0.05);
    const int n = 100000;
    std::vector<uint8_t> buf;
    RangeEncoder enc(buf);
    BitModel m;
    for (int i = 0; i < n; ++i) enc.encode(m, p(rng));
    enc.finish();
    double entropy = n * (-(0.05 * std::log2(0.05) + 0.95 * std::log2(0.95)));
    EXPECT_LT(buf.size() * 8.0, entropy * 1.06);
    EXPECT_GT(buf.size() * 8.0, entropy * 0.9);
}

TEST(RangeCoder, ExtremeValuesRoundTrip) {
    std::vector<uint8_t> buf;
    const std::vector<int32_t> vals = {0, 1, -1, INT32_MAX - 1, -(INT32_MAX - 1), 65535, -65536};
    {
        RangeEncoder enc(buf);
        SIntModel s;
        for (int32_t v : vals) encode_sint(enc, s, v);
        enc.finish();
    }
    RangeDecoder dec(buf.data(), buf.size());
    SIntModel s;
    for (int32_t v : vals) {
        int32_t got;
        ASSERT_TRUE(decode_sint(dec, s, got));
        EXPECT_EQ(got, v);
    }
}

TEST(RangeCoder, TruncatedStreamIsDetected) {
    std::vector<uint8_t> buf;
    {
        RangeEncoder enc(buf);
        UIntModel u;
        for (int i = 0; i < 2000; ++i) encode_uint(enc, u, uint32_t(i * 37 % 1001));
        enc.finish();
    }
    RangeDecoder dec(buf.data(), buf.size() / 2);
    UIntModel u;
    for (int i = 0; i < 2000; ++i) {
        uint32_t v;
        if (!decode_uint(dec, u, v)) break;
    }
    EXPECT_TRUE(dec.overrun());
}

// The encoder codes a mesh's positions once and resumes from a snapshot for
// every quantiser step: the resumed stream, after any prefix, must be the
// uninterrupted one byte for byte, so carry and pending bytes must survive.
TEST(RangeCoder, ResumedFromSnapshotIsTheUninterruptedStream) {
    std::mt19937 rng(99);
    // (A carry pending at the snapshot, cache_size > 1, comes about once in
    // 256 snapshots of random bits: hence many short trials.)
    for (int trial = 0; trial < 4000; ++trial) {
        const int head = int(rng() % 400), tail = int(rng() % 400);
        std::vector<int> bits(size_t(head + tail));
        // Long runs of skewed bits make 0xFF bytes and pending carries likely.
        std::bernoulli_distribution skew(trial % 4 ? 0.5 : 0.02);
        for (int& b : bits) b = skew(rng);
        std::vector<uint8_t> whole = {7, 7, 7};
        BitModel m1;
        {
            RangeEncoder enc(whole);
            for (int b : bits) enc.encode(m1, b);
            enc.finish();
        }
        std::vector<uint8_t> scratch;
        BitModel m2;
        RangeEncoder::Snapshot snap;
        {
            RangeEncoder enc(scratch);
            for (int i = 0; i < head; ++i) enc.encode(m2, bits[size_t(i)]);
            snap = enc.snapshot();
        }
        std::vector<uint8_t> resumed = {7, 7, 7};
        {
            RangeEncoder enc(resumed, snap);
            for (int i = head; i < head + tail; ++i) enc.encode(m2, bits[size_t(i)]);
            enc.finish();
        }
        ASSERT_EQ(resumed, whole) << "trial " << trial << " head " << head;
    }
}
