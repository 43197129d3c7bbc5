// From the caller's image to the planes the codec fits, and back: sanitising
// (NaN -> 0, +-Inf -> +-65504, the largest half: the encoder refuses such
// values, the decoder's reference planes may hold them), padding 1-pixel-wide images
// to the 2-pixel minimum a triangulation needs, and the YCoCg colour transform.
#pragma once
#include <cstdint>
#include <vector>

#include "gtri/codec.h"

namespace gtri {

// The most planes an image has (format version 11; container.h's kMaxChannels).
constexpr int kMaxPlaneChannels = 64;

struct PlaneLayout {
    int width = 0, height = 0;      // the image
    int grid_w = 0, grid_h = 0;     // the coded domain
    int channels = 0;
    bool ycocg = false;             // channels 0..2 coded as Y, Co, Cg
    int alpha = -1;                 // index of the alpha channel, if any
    uint64_t log_channels = 0;      // bit c: channel c coded through the log transfer
    uint64_t pq_channels = 0;       // bit c: channel c coded through the PQ transfer (disjoint from the log's)
};

// The log transfer (format version 11, docs/FORMAT.md "Reconstruction"):
// float colour and depth are fitted and quantised as
// T(v) = sign(v) log2(1 + |v| 2^14) / log2(1 + 2^14), so that their error is
// relative to their size (a highlight of 40 and a shadow of 0.01 alike)
// rather than absolute; T(0) = 0, T(1) = 1, T(65504) about 2.14.
float to_log_transfer(float v);
// The inverse, |t| clamped to T(65504) so that no value leaves the half range.
float from_log_transfer(float t);

// The PQ transfer (format version 17): SMPTE ST 2084's perceptual
// quantiser with 1.0 = 100 cd/m^2, so 100 is its peak of 10,000 cd/m^2:
// P(v) = ((c1 + c2 y^m1) / (1 + c3 y^m1))^m2, y = clamp(v / 100, 0, 1).
// Float colour is fitted and quantised as P(v), where a viewer of an HDR
// image sees its error; the encoder takes it for colour channels whose
// values all lie in [0, kPqPeak] (the log transfer for the others).
constexpr float kPqPeak = 100.0f;
float to_pq_transfer(float v);
// The inverse, t clamped to [0, 1]: values in [0, 100].
float from_pq_transfer(float t);
// Channel c's value v in its coded domain (its transfer's, or v itself).
float to_channel_transfer(const PlaneLayout& L, int c, float v);

PlaneLayout plan_layout(int w, int h, int channels, int alpha_channel);

// Planar grid_w x grid_h coded planes.
std::vector<float> to_coded_planes(const Image& img, const PlaneLayout& L);
// Back to a width x height image.
void from_coded_planes(const std::vector<float>& coded, const PlaneLayout& L, Image& out);
// True when the coded planes are laid out as the image's own (no padding),
// so the decoder can render straight into the image and then call
// finish_in_place().
bool renders_in_place(const PlaneLayout& L);
void finish_in_place(const PlaneLayout& L, Image& out);
// out.resize() for an image about to be filled, its buffer marked for huge
// pages first (fewer page faults when it is filled).
void allocate_image(Image& out, int w, int h, int channels);

// Sum of squared errors against `ref`, in the image domain (after the
// inverse transform), over the image's own pixels, of the values a reader
// gets in each channel's pixel type (`types`, one per channel): integer
// types clamped to [0, 1] and rounded to their quantum as the plugin rounds
// them, float types as rendered.
double squared_error(const std::vector<float>& coded, const PlaneLayout& L, const Image& ref,
                     const std::vector<PixelType>& types);

}  // namespace gtri
