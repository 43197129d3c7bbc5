// The palette layer (format version 13, the 'L' chunk; docs/FORMAT.md,
// section `L`): an image of at most kMaxPaletteColours distinct pixels
// (masks, id passes, flat drawings such as the Shepp-Logan phantom) held
// exactly, as its colours and a map of which colour each pixel takes. The
// map is range-coded in raster order with the labels of the pixel's
// neighbours W, N, NW and NE as context: "the same as W", "as N", "as NE",
// "as NW", else the label itself, so the inside of a region costs almost nothing
// and a boundary pixel a few bits. A file with the layer decodes to it
// exactly, whatever its mesh renders. Also here: an image's distinct
// colours by frequency (count_colours), which the exact palette and the
// encoder's reduced one (enc/reduced_palette.h) start from.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "gtri/codec.h"

namespace gtri {

constexpr int kMaxPaletteColours = 256;

struct PaletteImage {
    int width = 0, height = 0, channels = 0;
    std::vector<float> colours;   // colour k's channel c at k * channels + c, most frequent first
    std::vector<uint8_t> labels;  // per pixel, raster order
    int size() const { return channels > 0 ? int(colours.size() / size_t(channels)) : 0; }
};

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

// The image's palette form, when it has at most kMaxPaletteColours distinct
// pixels (compared bit for bit); false otherwise (it stops at the first
// pixel past the limit, so a photograph costs a few hundred pixels).
bool make_palette_image(const Image& img, PaletteImage& out);

// Version 14 codes the colours as levels when every value is one: a byte
// after the colour count says which, and the levels (their differences,
// colour to colour) open the range-coded stream. Version 13 stores them as
// floats, 4 bytes a channel (three quarters of a drawing's palette layer of
// 250 colours).
constexpr int kPaletteLevelsVersion = 14;
constexpr uint8_t kPaletteLevels8 = 1;   // level / 255, as an 8-bit sample reads
constexpr uint8_t kPaletteLevels16 = 2;  // level / 65535

// Version 15 models the labels with a wide context (which of the four
// neighbours are equal, and which way a side runs) instead of three bits
// and may code a new label with a tree for each west label (a byte after the
// colours says which); its colour form byte also allows floats (0).
constexpr int kPaletteLabelFormVersion = 15;
constexpr uint8_t kPaletteFloats = 0;     // (version 15) the colours as 4-byte floats
constexpr uint8_t kPaletteKeyedTree = 1;  // (version 15, label model byte) a tree per west label

// Version 16 predicts each of the labels' decisions by mixing three
// contexts (format/logistic_mixing.h): the flags by version 15's context,
// a wider one (labels two rows up and three along) and the neighbours'
// pattern alone; the new-label tree by the W label, the N label and the pair.
// Its label model byte is 0 (no other form yet).
constexpr int kPaletteMixedVersion = 16;

// Appends the 'L' chunk's body and returns the file version it needs. For
// `version` 16 (what the encoder writes) that is 16; for 15 it is 15, with
// whichever escape tree makes the smaller body; below it the older forms
// (for tests of older readers): 14 when the colours are levels of 8 or 16
// bits, else 13 (floats). A level decodes to level / 255 (or 65535) in single precision;
// `integer_image` (every channel read back as 8 or 16-bit integers, which
// cannot tell the last bit) also takes level × (1 / 255) for it, as OIIO's
// own conversion gives it.
// The encoder's rate-distortion choice of labels (version 15): each pixel
// takes, of its nearest colour (its label in the PaletteImage) and the
// labels of its neighbours W, N, NE and NW, the one of the least squared
// error against `target` (summed over the channels) + lambda × its bits
// under the models as they stand (the nearest colour's bits in part when the
// pixel after or below it has the same nearest colour). Along an anti-aliased side a shade then
// takes its neighbour's colour where a new label would cost more than it
// saves.
struct LabelChoice {
    const Image* target = nullptr;  // width x height x channels of the palette image
    double lambda = 0;              // squared error a bit is worth
    // Bits priced with the models a coding of the nearest colours ends
    // with, instead of the adaptive models as they stand: a choice then does
    // not make the next one cheaper (no cascade of one colour along a side;
    // better on some drawings, worse on others, so the encoder tries both).
    bool frozen_pricing = false;
};

// With a `limit`, the coding stops once the labels' stream passes that
// many bytes (a body that cannot fit costs no more than the limit): the
// return is then 0 and `out` holds a partial body.
int encode_palette(const PaletteImage& p, std::vector<uint8_t>& out, bool integer_image = false,
                   int version = kPaletteMixedVersion, const LabelChoice* choice = nullptr,
                   size_t limit = SIZE_MAX);

// Reads a body of a file of `version` for an image of w x h x channels and
// paints every pixel of `out` (planar, allocated to that size) with its
// colour; `out` null: the body is only checked. A damaged body is an
// error, never a partial paint reported as success.
Status decode_palette(const uint8_t* data, size_t size, int version, int w, int h, int channels, Image* out);

}  // namespace gtri
