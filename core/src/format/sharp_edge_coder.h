// The sharp-edge flags of format version 2: one binary decision per interior
// edge, edges in interior_edges() order (sorted vertex pairs). Context: how
// many sharp edges already coded touch each end (0, 1, 2+) — sharp edges come
// in chains, so a flag next to a coded sharp edge is likely set.
#pragma once
#include <cstdint>
#include <vector>

#include "format/range_coder.h"
#include "format/wedges.h"

namespace gtri {

void encode_sharp_flags(RangeEncoder& rc, const std::vector<Edge>& edges, size_t vertices,
                        const std::vector<uint8_t>& sharp);
bool decode_sharp_flags(RangeDecoder& rc, const std::vector<Edge>& edges, size_t vertices,
                        std::vector<uint8_t>& sharp);

}  // namespace gtri
