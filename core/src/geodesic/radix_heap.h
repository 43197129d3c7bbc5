// A monotone priority queue (radix heap, Ahuja–Mehlhorn–Orlin–Tarjan) for
// non-negative double keys. Fast marching only ever pushes keys at least as
// large as the last one popped, which lets a radix heap replace a binary heap:
// elements live in 65 buckets by the highest bit in which their key differs
// from the last popped key, so a pop touches a short bucket instead of
// sifting through log n cache lines of a large heap.
//
// Non-negative IEEE doubles order like their bit patterns as unsigned
// integers, so the buckets work on the bits directly.
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

namespace gtri {

class RadixHeap {
public:
    bool empty() const { return size_ == 0; }
    void clear() {
        for (auto& b : buckets_) b.clear();
        size_ = 0;
        last_ = 0;
    }
    // Keys below the last popped key (rounding in a caller's arithmetic) are
    // raised to it: they come out next, which is where they belong.
    void push(double key, int32_t value) {
        uint64_t k = bits(key);
        if (k < last_) k = last_;
        buckets_[bucket(k)].push_back({k, value});
        ++size_;
    }
    // The smallest key and its value; ties come out in an unspecified but
    // deterministic order. Requires !empty().
    std::pair<double, int32_t> pop() {
        if (buckets_[0].empty()) {
            size_t i = 1;
            while (buckets_[i].empty()) ++i;
            auto& b = buckets_[i];
            uint64_t m = b[0].first;
            for (const Entry& e : b) {
                const uint64_t k = e.first;  // by value: the member is not 8-aligned
                m = k < m ? k : m;
            }
            last_ = m;
            for (const Entry& e : b) buckets_[bucket(e.first)].push_back(e);
            b.clear();
        }
        auto e = buckets_[0].back();
        buckets_[0].pop_back();
        --size_;
        double key;
        std::memcpy(&key, &e.first, sizeof key);
        return {key, e.second};
    }

private:
    static uint64_t bits(double d) {
        if (!(d > 0)) return 0;  // -0.0 and NaN (never expected) sort first
        uint64_t k;
        std::memcpy(&k, &d, sizeof k);
        return k;
    }
    size_t bucket(uint64_t k) const { return k == last_ ? 0 : size_t(64 - __builtin_clzll(k ^ last_)); }

    // 12 bytes, not 16: a full wave over a large grid holds millions of
    // entries at once (x86 and ARMv8 load the unaligned key at full speed).
#pragma pack(push, 4)
    struct Entry {
        uint64_t first;
        int32_t second;
    };
#pragma pack(pop)
    static_assert(sizeof(Entry) == 12, "entry padding");
    std::array<std::vector<Entry>, 65> buckets_;
    size_t size_ = 0;
    uint64_t last_ = 0;
};

}  // namespace gtri
