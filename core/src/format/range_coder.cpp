#include "format/range_coder.h"

namespace gtri {

void RangeEncoder::shift_low() {
    if (uint32_t(low_) < 0xFF000000u || (low_ >> 32) != 0) {
        uint8_t carry = uint8_t(low_ >> 32);
        uint8_t temp = cache_;
        do {
            out_.push_back(uint8_t(temp + carry));
            temp = 0xFF;
        } while (--cache_size_ != 0);
        cache_ = uint8_t(low_ >> 24);
    }
    ++cache_size_;
    low_ = (low_ & 0x00FFFFFFu) << 8;
}

void RangeEncoder::encode(BitModel& m, int bit) {
    encode_p0(m.p0, bit);
    m.update(bit);
}

void RangeEncoder::encode_p0(uint32_t p0, int bit) {
    uint32_t bound = (range_ >> 12) * p0;
    if (!bit) {
        range_ = bound;
    } else {
        low_ += bound;
        range_ -= bound;
    }
    while (range_ < kRangeTop) {
        range_ <<= 8;
        shift_low();
    }
}

void RangeEncoder::encode_direct(uint32_t value, int nbits) {
    for (int i = nbits - 1; i >= 0; --i) {
        range_ >>= 1;
        if ((value >> i) & 1) low_ += range_;
        while (range_ < kRangeTop) {
            range_ <<= 8;
            shift_low();
        }
    }
}

RangeEncoder::Snapshot RangeEncoder::snapshot() const {
    Snapshot s;
    s.emitted.assign(out_.begin() + long(start_), out_.end());
    s.low = low_;
    s.cache_size = cache_size_;
    s.range = range_;
    s.cache = cache_;
    return s;
}

RangeEncoder::RangeEncoder(std::vector<uint8_t>& out, const Snapshot& s)
    : out_(out), start_(out.size()), low_(s.low), range_(s.range), cache_(s.cache), cache_size_(s.cache_size) {
    out_.insert(out_.end(), s.emitted.begin(), s.emitted.end());
}

void RangeEncoder::finish() {
    for (int i = 0; i < 5; ++i) shift_low();
    // The first byte LZMA-style coders emit is always the initial cache (0):
    // drop it, the decoder starts with it implied.
    out_.erase(out_.begin() + long(start_));
}

RangeDecoder::RangeDecoder(const uint8_t* data, size_t size) : data_(data), size_(size) {
    for (int i = 0; i < 4; ++i) code_ = (code_ << 8) | next_byte();
}

uint32_t RangeDecoder::decode_direct(int nbits) {
    uint32_t v = 0;
    for (int i = 0; i < nbits; ++i) {
        range_ >>= 1;
        uint32_t bit = code_ >= range_ ? 1u : 0u;
        if (bit) code_ -= range_;
        v = (v << 1) | bit;
        while (range_ < kRangeTop) {
            range_ <<= 8;
            code_ = (code_ << 8) | next_byte();
        }
    }
    return v;
}

void encode_uint(RangeEncoder& rc, UIntModel& m, uint32_t v) {
    uint64_t x = uint64_t(v) + 1;
    int e = 0;
    while ((x >> (e + 1)) != 0) ++e;
    for (int i = 0; i < e; ++i) rc.encode(m.prefix[i], 1);
    if (e < UIntModel::kMaxExp) rc.encode(m.prefix[e], 0);
    for (int i = e - 1; i >= 0; --i) {
        int bit = int((x >> i) & 1);
        int pos = e - 1 - i;  // 0 = most significant mantissa bit
        rc.encode(m.mantissa[e][pos < 2 ? pos : 2], bit);
    }
}

bool decode_uint(RangeDecoder& rc, UIntModel& m, uint32_t& v) {
    int e = 0;
    while (e < UIntModel::kMaxExp && rc.decode(m.prefix[e])) ++e;
    if (e >= UIntModel::kMaxExp) return false;
    uint64_t x = 1;
    for (int i = e - 1; i >= 0; --i) {
        int pos = e - 1 - i;
        x = (x << 1) | uint64_t(rc.decode(m.mantissa[e][pos < 2 ? pos : 2]));
    }
    v = uint32_t(x - 1);
    return true;
}

void encode_sint(RangeEncoder& rc, SIntModel& m, int32_t v) {
    rc.encode(m.zero, v == 0);
    if (v == 0) return;
    rc.encode(m.sign, v < 0);
    uint32_t mag = v < 0 ? uint32_t(-(int64_t)v) : uint32_t(v);
    encode_uint(rc, m.magnitude, mag - 1);
}

bool decode_sint(RangeDecoder& rc, SIntModel& m, int32_t& v) {
    if (rc.decode(m.zero)) { v = 0; return true; }
    int neg = rc.decode(m.sign);
    uint32_t mag;
    if (!decode_uint(rc, m.magnitude, mag) || mag >= 0x7FFFFFFFu) return false;
    v = neg ? -int32_t(mag + 1) : int32_t(mag + 1);
    return true;
}

}  // namespace gtri
