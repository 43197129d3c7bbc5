// The palette layer (format version 13, the 'L' chunk; docs/FORMAT.md,
// section `L`): an image of at most kMaxPaletteColours distinct pixels
// (masks, id passes, flat drawings such as the Shepp-Logan phantom) held
// exactly, as its colours and a map of which colour each pixel takes. The
// map is range-coded in raster order with the labels of the pixel's
// neighbours W, N, NW and NE as context: "the same as W", "as N", "as NE",
// "as NW", else the label itself, so the inside of a region costs almost nothing
// and a boundary pixel a few bits. A file with the layer decodes to it
// exactly, whatever its mesh renders.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "gtri/codec.h"

namespace gtri {

constexpr int kMaxPaletteColours = 256;

struct PaletteImage {
    int width = 0, height = 0, channels = 0;
    std::vector<float> colours;   // colour k's channel c at k * channels + c, in order of first use
    std::vector<uint8_t> labels;  // per pixel, raster order
    int size() const { return channels > 0 ? int(colours.size() / size_t(channels)) : 0; }
};

// The image's palette form, when it has at most kMaxPaletteColours distinct
// pixels (compared bit for bit); false otherwise (it stops at the first
// pixel past the limit, so a photograph costs a few hundred pixels).
bool make_palette_image(const Image& img, PaletteImage& out);

// The 'L' chunk's body.
void encode_palette(const PaletteImage& p, std::vector<uint8_t>& out);

// Reads a body for an image of w x h x channels and paints every pixel of
// `out` (planar, allocated to that size) with its colour; `out` null: the
// body is only checked. A damaged body is an error, never a partial paint
// reported as success.
Status decode_palette(const uint8_t* data, size_t size, int w, int h, int channels, Image* out);

}  // namespace gtri
