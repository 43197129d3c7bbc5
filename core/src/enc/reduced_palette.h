// A drawing's palette form when it has more distinct pixels than a palette
// holds, or more than the budget can label: the K most frequent colours,
// every pixel given the nearest of them (docs/ENCODER.md, "The reduced
// palette"). A chart's or icon's pixels are a few flat colours and the
// anti-aliased shades between them; the shades become their nearest flat
// colour, an error of a fraction of the contrast on a pixel in a hundred,
// and the palette layer (format/palette_coder.h) codes the rest exactly.
#pragma once
#include "format/palette_coder.h"
#include "gtri/codec.h"

namespace gtri {

// (ColourCounts, count_colours: format/palette_coder.h.)
// The palette image of the k (1 .. kMaxPaletteColours) most frequent
// colours, each pixel the nearest of them (the least squared difference
// over the channels; ties to the more frequent).
PaletteImage reduced_palette(const ColourCounts& counts, int width, int height, int k);

}  // namespace gtri
