// What every candidate encoder of one image shares, made once: the image as
// the encoder codes it (layout, coded planes, their row prefix sums, the
// frequent values snaps are made of), and the adaptive meshes' geodesic seeds.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

#include "common/planes.h"
#include "enc/plane_moments.h"
#include "format/value_snaps.h"
#include "gtri/codec.h"

namespace gtri {

// The channels of a half or float image that each transfer codes
// (planes.h), by their names, the name or its last part after a dot:
// colour (R, G, B, Y) through the PQ transfer when every value of every
// colour channel lies in [0, kPqPeak] and the choice is Auto, else, like depth (Z,
// Depth, depth), through the log transfer; alpha never. Data channels
// (normals, ids, mattes) stay linear.
struct TransferChannels {
    uint64_t log = 0, pq = 0;
};
TransferChannels transfer_channels(const EncodeInput& in, EncodeParams::Transfer choice);

// Each channel's pixel type (EncodeInput::channel_types, else pixel_type).
std::vector<PixelType> channel_types_of(const EncodeInput& in);

// The prefix sums are 24 bytes a pixel and channel (100 MB for a grey
// 2048² image): one copy for all candidates.
struct CodedImage {
    PlaneLayout layout;
    std::vector<float> coded;
    std::vector<const float*> planes;
    std::unique_ptr<PlaneMoments> moments;
    // Per coded channel, its most frequent exact values (value_snaps.h);
    // empty when snaps are off.
    std::vector<std::vector<FrequentValue>> frequent;
    CodedImage(const EncodeInput& in, bool snaps, EncodeParams::Transfer transfer);
};

// The adaptive mesh's geodesic seeds do not depend on the sharp edges, and
// farthest point sampling is greedy, so fewer seeds are a prefix of more:
// the adaptive candidates of `auto` (with and without sharp edges, two seed
// densities) draw once, as many as the densest needs (the first to ask;
// the others wait or find them ready), and take prefixes.
class SeedCache {
public:
    explicit SeedCache(int densest_divisor) : densest_divisor_(densest_divisor) {}
    int densest_divisor() const { return densest_divisor_; }
    // The first `count` seeds; draw(n) makes n of them (called with
    // draw_count, the densest candidate's need, the first time).
    std::vector<int32_t> get(int count, int draw_count, const std::function<std::vector<int32_t>(int)>& draw);

private:
    std::mutex mutex_;
    const int densest_divisor_;
    int drawn_ = 0;  // the count drawn (seeds_ may hold fewer: every pixel a seed)
    std::vector<int32_t> seeds_;
};

}  // namespace gtri
