// Little helpers for the byte layer: an appending writer and a bounds-checked
// reader. The reader never reads past its end; a failed read sets `ok=false`
// and returns zeros, so parsers check `ok` once after a group of reads.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace gtri {

// Bytes the LEB128 encoding of v takes.
inline size_t varint_size(uint64_t v) {
    size_t n = 1;
    while (v >= 0x80) { v >>= 7; ++n; }
    return n;
}

struct ByteWriter {
    std::vector<uint8_t>& out;
    explicit ByteWriter(std::vector<uint8_t>& o) : out(o) {}
    void u8(uint32_t v) { out.push_back(uint8_t(v)); }
    void u32le(uint32_t v) { for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i))); }
    // LEB128: 7 bits a byte, low bits first, high bit = more follows.
    void varint(uint64_t v) {
        while (v >= 0x80) { out.push_back(uint8_t(v | 0x80)); v >>= 7; }
        out.push_back(uint8_t(v));
    }
    void bytes(const void* p, size_t n) {
        const uint8_t* b = static_cast<const uint8_t*>(p);
        out.insert(out.end(), b, b + n);
    }
    void str(const std::string& s) { varint(s.size()); bytes(s.data(), s.size()); }
};

struct ByteReader {
    const uint8_t* p;
    size_t size, pos = 0;
    bool ok = true;
    ByteReader(const uint8_t* d, size_t n) : p(d), size(n) {}
    size_t remaining() const { return size - pos; }
    uint32_t u8() {
        if (pos >= size) { ok = false; return 0; }
        return p[pos++];
    }
    uint32_t u32le() {
        if (remaining() < 4) { ok = false; pos = size; return 0; }
        uint32_t v = 0;
        for (int i = 0; i < 4; ++i) v |= uint32_t(p[pos + i]) << (8 * i);
        pos += 4;
        return v;
    }
    // At most 10 bytes; a value that does not fit 64 bits fails.
    uint64_t varint() {
        uint64_t v = 0;
        for (int shift = 0; shift < 64; shift += 7) {
            if (pos >= size) { ok = false; return 0; }
            uint8_t b = p[pos++];
            v |= uint64_t(b & 0x7F) << shift;
            if (!(b & 0x80)) return v;
        }
        ok = false;
        return 0;
    }
    bool bytes(void* dst, size_t n) {
        if (remaining() < n) { ok = false; pos = size; return false; }
        uint8_t* d = static_cast<uint8_t*>(dst);
        for (size_t i = 0; i < n; ++i) d[i] = p[pos + i];
        pos += n;
        return true;
    }
    // A length-prefixed string of at most max_len bytes.
    std::string str(size_t max_len) {
        uint64_t n = varint();
        if (!ok || n > max_len || n > remaining()) { ok = false; return {}; }
        std::string s(reinterpret_cast<const char*>(p + pos), size_t(n));
        pos += size_t(n);
        return s;
    }
};

}  // namespace gtri
