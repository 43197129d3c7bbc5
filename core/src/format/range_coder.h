// Adaptive binary range coder (carry-less low/cache scheme as in LZMA) and
// the integer binarisations built on it. Probabilities are 12-bit and adapt
// fast at first, then slowly (the rate depends on how often a model was used),
// which suits the short streams of a low-rate image file.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace gtri {

// Both coders renormalise by bytes while the range is below this.
constexpr uint32_t kRangeTop = 1u << 24;

// Probability that the next bit is 0, in 1/4096, plus a use counter.
struct BitModel {
    uint16_t p0 = 2048;
    uint8_t uses = 0;
    void update(int bit) {
        static const uint8_t kShift[8] = {2, 3, 3, 4, 4, 4, 5, 5};
        int shift = uses < 8 ? kShift[uses] : 5;
        if (uses < 255) ++uses;
        if (bit) p0 = uint16_t(p0 - (p0 >> shift));
        else p0 = uint16_t(p0 + ((4096 - p0) >> shift));
        if (p0 < 31) p0 = 31;
        if (p0 > 4096 - 31) p0 = 4096 - 31;
    }
};

class RangeEncoder {
public:
    explicit RangeEncoder(std::vector<uint8_t>& out) : out_(out), start_(out.size()) {}
    // A coder stopped after some symbols: what it emitted into its output
    // since it started, and its registers. Resuming from it (into another
    // output, after the same prefix or a different one) continues the same
    // stream, byte for byte.
    struct Snapshot {
        std::vector<uint8_t> emitted;
        uint64_t low = 0, cache_size = 1;
        uint32_t range = 0xFFFFFFFFu;
        uint8_t cache = 0;
    };
    Snapshot snapshot() const;
    // Appends s.emitted to `out` and carries on from s.
    RangeEncoder(std::vector<uint8_t>& out, const Snapshot& s);
    void encode(BitModel& m, int bit);
    // A bit at P(0) = p0 / 4096 (1 ... 4095) from a model of the caller's.
    void encode_p0(uint32_t p0, int bit);
    void encode_direct(uint32_t value, int nbits);  // equiprobable bits, MSB first
    void finish();
    // Bytes emitted so far plus what is pending: an estimate of the size.
    size_t bytes_so_far() const { return out_.size() - start_ + cache_size_ + 4; }
private:
    void shift_low();
    std::vector<uint8_t>& out_;
    size_t start_;
    uint64_t low_ = 0;
    uint32_t range_ = 0xFFFFFFFFu;
    uint8_t cache_ = 0;
    uint64_t cache_size_ = 1;
};

class RangeDecoder {
public:
    RangeDecoder(const uint8_t* data, size_t size);
    // Inline: every stage of the decoder spends its time in this call.
    int decode(BitModel& m) {
        const int bit = decode_p0(m.p0);
        m.update(bit);
        return bit;
    }
    int decode_p0(uint32_t p0) {
        const uint32_t bound = (range_ >> 12) * p0;
        int bit;
        if (code_ < bound) {
            range_ = bound;
            bit = 0;
        } else {
            code_ -= bound;
            range_ -= bound;
            bit = 1;
        }
        while (range_ < kRangeTop) {
            range_ <<= 8;
            code_ = (code_ << 8) | next_byte();
        }
        return bit;
    }
    uint32_t decode_direct(int nbits);
    // True when the decoder had to invent bytes past the end: the stream was
    // truncated (a valid stream never needs more than the 4 flushed bytes).
    bool overrun() const { return overrun_ > 0; }
    // Bytes taken from the stream so far (4 ahead of the symbols decoded:
    // differences between two points are what a section cost, to a byte).
    size_t bytes_read() const { return pos_; }
private:
    uint8_t next_byte() {
        if (pos_ < size_) return data_[pos_++];
        ++overrun_;
        return 0;
    }
    const uint8_t* data_;
    size_t size_, pos_ = 0;
    uint32_t range_ = 0xFFFFFFFFu, code_ = 0;
    size_t overrun_ = 0;
};

// Adaptive Exp-Golomb binarisation of unsigned integers < 2^31: the exponent
// in unary, each unary position with its own model, then the mantissa bits,
// the top two of each exponent modelled, the rest near-uniform but adaptive.
struct UIntModel {
    static constexpr int kMaxExp = 31;
    BitModel prefix[kMaxExp + 1];
    BitModel mantissa[kMaxExp + 1][3];
};

void encode_uint(RangeEncoder& rc, UIntModel& m, uint32_t v);
// Returns false on a corrupt value (exponent out of range).
bool decode_uint(RangeDecoder& rc, UIntModel& m, uint32_t& v);

// Signed integer: zero flag, sign, magnitude-1.
struct SIntModel {
    BitModel zero, sign;
    UIntModel magnitude;
};
void encode_sint(RangeEncoder& rc, SIntModel& m, int32_t v);
bool decode_sint(RangeDecoder& rc, SIntModel& m, int32_t& v);

// One coding routine for both directions (template <class IO>): `bit`
// codes b and returns it when encoding, returns the decoded bit when
// decoding; `uint` / `sint` code v in place and fail on a corrupt value.
struct RangeEncoding {
    static constexpr bool kEncodes = true;
    RangeEncoder& rc;
    int bit(BitModel& m, int b) {
        rc.encode(m, b);
        return b;
    }
    int bit_p0(uint32_t p0, int b) {
        rc.encode_p0(p0, b);
        return b;
    }
    bool uint(UIntModel& m, uint32_t& v) {
        encode_uint(rc, m, v);
        return true;
    }
    bool sint(SIntModel& m, int32_t& v) {
        encode_sint(rc, m, v);
        return true;
    }
};

struct RangeDecoding {
    static constexpr bool kEncodes = false;  // (the values passed in are not read)
    RangeDecoder& rc;
    int bit(BitModel& m, int) { return rc.decode(m); }
    int bit_p0(uint32_t p0, int) { return rc.decode_p0(p0); }
    bool uint(UIntModel& m, uint32_t& v) { return decode_uint(rc, m, v); }
    bool sint(SIntModel& m, int32_t& v) { return decode_sint(rc, m, v); }
};

}  // namespace gtri
