// The texture layer (format version 12, docs/FORMAT.md "X: texture"): what
// the mesh leaves of a photograph — the residual of its spline in the coded
// planes — as 9/7 wavelet coefficients (common/wavelet.h), uniformly
// quantised with a dead zone and range-coded with contexts from each
// coefficient's coded neighbours and its parent. The mesh keeps the edges;
// the layer carries the texture a linear spline cannot, where the encoder
// finds that it pays (enc/texture_layer.h).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "gtri/codec.h"

namespace gtri {

// Step code k (1 .. kMaxTextureStep) is a quantiser step of 2^(k/64 - 32)
// before the band's scaling (a table and ldexp, so that every machine
// computes the same steps); 1/64 of an octave apart, so that a rate's
// budget is filled to about 1 %. 0: the channel carries no texture.
constexpr int kMaxTextureStep = 2304;  // 2^4
float texture_step(int code);

// The forward transform of the residual planes (grid_w x grid_h each),
// kept so that many steps can be tried on one transform.
struct TextureCoefficients {
    int width = 0, height = 0, channels = 0, levels = 0;
    std::vector<float> coefficients;  // planar, Mallat layout per plane
};
TextureCoefficients analyse_texture(const std::vector<float>& residual, int width, int height, int channels);

// Appends the layer's bytes for these step codes (one a channel) to `out`
// and returns how many it appended.
size_t encode_texture(const TextureCoefficients& t, const std::vector<int>& steps, std::vector<uint8_t>& out);

// Adds the decoded layer to `planes` (channels planes of width x height).
// Fails with a message on a corrupt or truncated layer.
Status decode_texture(const uint8_t* data, size_t size, int width, int height, int channels, float* planes);

}  // namespace gtri
