// Spline coefficients (quantised vertex values), one channel after another,
// vertices in canonical order. Each value is predicted by the mean of its
// already-coded mesh neighbours; the residual is coded with an adaptive model
// chosen by the neighbours' spread (flat areas and edges get their own
// statistics).
#pragma once
#include <cstdint>
#include <vector>

#include "format/range_coder.h"

namespace gtri {

// Neighbour lists (CSR) of the final mesh.
struct VertexGraph {
    std::vector<int32_t> start, list;
};

// The prediction of unknown v from its neighbours coded before it (the
// previous value `last` when it has none), and the residual's context.
int32_t predict_coefficient(const VertexGraph& g, const std::vector<int32_t>& q, size_t v, int32_t last, int& ctx);

void encode_coefficients(RangeEncoder& rc, const VertexGraph& g, const std::vector<int32_t>& q);
bool decode_coefficients(RangeDecoder& rc, const VertexGraph& g, size_t count, std::vector<int32_t>& q);

}  // namespace gtri
