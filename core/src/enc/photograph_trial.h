// The photograph shortcut's low-resolution trial (docs/ENCODER.md, "The
// photograph shortcut"): whether the texture layer over four corners beats
// the mesh is asked of the image box-reduced by an integer factor to at
// most kTrialPixels (at f times the full image's bits a pixel: encoder.cpp
// says why), instead of the full image.
// Effort 1's mesh on the full image was nine tenths of a photograph's
// encode; on the reduced one it costs a fixed fraction of a second at any
// size, and the full image then gets the layer over four corners alone.
#pragma once
#include <cstdint>

#include "gtri/codec.h"

namespace gtri {

// The trial image's most pixels (256 x 256): a photograph of up to 512 x 512
// is tried at half size, larger ones at most at this size (camera upscaled
// to 1024² at 0.1 bpp in 1.35 s through oiiotool; 1.73 s with 2^18).
constexpr int64_t kTrialPixels = int64_t(1) << 16;
// Its fewest pixels in either direction: smaller images are tried whole.
constexpr int kTrialMinSide = 64;

// An image reduced for the trial, and the input that points at it.
struct TrialInput {
    Image image;
    EncodeInput input;  // types, names and alpha of the original; no metadata
    int factor = 1;     // each trial pixel the mean of factor x factor pixels
};

// The smallest factor of at least 2 that brings `in` to kTrialPixels, and
// the image reduced by it (the blocks cut by the right and bottom borders
// averaged over what they hold). False when the reduced image would have
// a side under kTrialMinSide: `in` is then its own trial.
bool reduce_for_trial(const EncodeInput& in, TrialInput& out);

}  // namespace gtri
