// A drawing's palette form when it has more distinct pixels than a palette
// holds, or more than the budget can label: K colours, every pixel given the
// nearest of them (docs/ENCODER.md, "The reduced palette"). A chart's or
// icon's pixels are a few flat colours and the anti-aliased shades between
// them. The K colours start as the K most frequent and move by Lloyd's
// iterations to the mean of the pixels they take (each distinct colour
// weighted by its count), so that shades along many sides pull a colour of
// their own; the palette layer (format/palette_coder.h) codes the labels
// exactly.
#pragma once
#include "format/palette_coder.h"
#include "gtri/codec.h"

namespace gtri {

// Lloyd's iterations the reduced palette runs at most (it stops earlier
// when no pixel changes colour).
constexpr int kReducedPaletteIterations = 8;

// (ColourCounts, count_colours: format/palette_coder.h.)
// The palette image of k (1 .. kMaxPaletteColours) colours, each pixel the
// nearest of them (the least squared difference over the channels; ties to
// the colour first in the palette). `levels` 255 or 65535: every colour is
// kept a level of that many (float(l) / levels), as an integer image reads;
// 0: any float. `iterations` 0 gives the k most frequent colours as they are.
PaletteImage reduced_palette(const ColourCounts& counts, int width, int height, int k, int levels = 0,
                             int iterations = kReducedPaletteIterations);

}  // namespace gtri
