// A drawing's palette form when it has more distinct pixels than a palette
// holds, or more than the budget can label: the K most frequent colours,
// every pixel given the nearest of them (docs/ENCODER.md, "The reduced
// palette"). A chart's or icon's pixels are a few flat colours and the
// anti-aliased shades between them; the shades become their nearest flat
// colour, an error of a fraction of the contrast on a pixel in a hundred,
// and the palette layer (format/palette_coder.h) codes the rest exactly.
#pragma once
#include <cstdint>
#include <vector>

#include "format/palette_coder.h"
#include "gtri/codec.h"

namespace gtri {

// The image's distinct pixels (bit for bit), most frequent first (ties: the
// first seen first), and each pixel's index among them.
struct ColourCounts {
    int channels = 0;
    std::vector<float> colours;    // colour i's channel c at i * channels + c
    std::vector<uint32_t> counts;  // pixels of each colour
    std::vector<uint32_t> labels;  // per pixel, raster order
    size_t size() const { return counts.size(); }
};

// False when the image has more than `limit` distinct pixels (it stops at
// the first past it, so a photograph costs a fraction of its pixels).
bool count_colours(const Image& img, size_t limit, ColourCounts& out);

// The share of the pixels the k most frequent colours cover.
double covered_share(const ColourCounts& counts, int k);

// The palette image of the k (1 .. kMaxPaletteColours) most frequent
// colours, each pixel the nearest of them (the least squared difference
// over the channels; ties to the more frequent).
PaletteImage reduced_palette(const ColourCounts& counts, int width, int height, int k);

}  // namespace gtri
