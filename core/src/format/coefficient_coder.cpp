#include "format/coefficient_coder.h"

#include <algorithm>
#include <cstdlib>
#include <memory>

namespace gtri {

namespace {
constexpr int kContexts = 10;

struct CoefficientModels {
    SIntModel residual[kContexts];
};

}  // namespace

int32_t predict_coefficient(const VertexGraph& g, const std::vector<int32_t>& q, size_t v, int32_t last, int& ctx) {
    int64_t sum = 0;
    int32_t lo = INT32_MAX, hi = INT32_MIN;
    int n = 0;
    for (int32_t e = g.start[v]; e < g.start[v + 1]; ++e) {
        int32_t u = g.list[size_t(e)];
        if (size_t(u) >= v) continue;
        int32_t x = q[size_t(u)];
        sum += x;
        lo = std::min(lo, x);
        hi = std::max(hi, x);
        ++n;
    }
    if (n == 0) {
        ctx = kContexts - 1;
        return last;
    }
    int64_t spread = int64_t(hi) - lo;
    int c = 0;
    while (c < kContexts - 2 && (int64_t(1) << c) <= spread) ++c;
    ctx = c;
    // Rounded mean, symmetric for negative sums.
    int64_t mean = sum >= 0 ? (sum + n / 2) / n : -((-sum + n / 2) / n);
    return int32_t(mean);
}

void encode_coefficients(RangeEncoder& rc, const VertexGraph& g, const std::vector<int32_t>& q) {
    auto m = std::make_unique<CoefficientModels>();
    int32_t last = 0;
    for (size_t v = 0; v < q.size(); ++v) {
        int ctx;
        int32_t p = predict_coefficient(g, q, v, last, ctx);
        encode_sint(rc, m->residual[ctx], int32_t(int64_t(q[v]) - p));
        last = q[v];
    }
}

bool decode_coefficients(RangeDecoder& rc, const VertexGraph& g, size_t count, std::vector<int32_t>& q) {
    auto m = std::make_unique<CoefficientModels>();
    q.assign(count, 0);
    int32_t last = 0;
    for (size_t v = 0; v < count; ++v) {
        int ctx;
        int32_t p = predict_coefficient(g, q, v, last, ctx);
        int32_t r;
        if (!decode_sint(rc, m->residual[ctx], r) || rc.overrun()) return false;
        int64_t x = int64_t(p) + r;
        if (x < INT32_MIN / 2 || x > INT32_MAX / 2) return false;
        q[v] = int32_t(x);
        last = q[v];
    }
    return true;
}

}  // namespace gtri
