// How much of an image is flat colour: the share of its aligned 8 x 8 blocks
// whose samples are all equal, channel by channel. A cheap statistic that
// tells a photograph (almost no such block: sensor noise and texture
// everywhere) from a drawing, chart, mask, render or cartoon background,
// where the mesh searches earn their time (docs/ENCODER.md, "The
// photograph shortcut"). Images smaller than one block have none.
#pragma once
#include "gtri/codec.h"

namespace gtri {

constexpr int kFlatBlockSide = 8;

// The share in [0, 1] of the whole kFlatBlockSide-square blocks of `img`
// (from its top-left corner; the partial blocks at the right and bottom
// are left out) in which every channel is one value.
double flat_block_share(const Image& img);

}  // namespace gtri
