// The texture layer (format version 12, docs/FORMAT.md "X: texture"): what
// the mesh leaves of a photograph — the residual of its spline in the coded
// planes — as 9/7 wavelet coefficients (common/wavelet.h), uniformly
// quantised with a dead zone and range-coded with contexts from each
// coefficient's coded neighbours and its parent. The mesh keeps the edges;
// the layer carries the texture a linear spline cannot, where the encoder
// finds that it pays (enc/texture_layer.h). Version 14 adds the spatial
// transform, none: the residual's samples coded as they are, as one detail
// band. A flat-coloured drawing's residual lies on the pixels along its
// edges, one pixel wide, which the wavelet smears over every level.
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

enum class TextureTransform : uint8_t {
    Wavelet = 0,  // CDF 9/7, versions 12 and up
    Spatial = 1,  // none, version 14 and up
};
// The first file version whose layer starts with its transform's byte,
// and the first that may hold the spatial transform.
constexpr int kTextureTransformVersion = 14;
// The lowest file version that holds a layer of transform `t`.
int texture_version(TextureTransform t);

// The forward transform of the residual planes (grid_w x grid_h each),
// kept so that many steps can be tried on one transform.
struct TextureCoefficients {
    int width = 0, height = 0, channels = 0, levels = 0;  // levels 0 when spatial
    TextureTransform transform = TextureTransform::Wavelet;
    std::vector<float> coefficients;  // planar, Mallat layout per plane
    std::vector<uint8_t> edges;       // a spatial layer's contexts from the planes it is added to
};
// `base`: the planes the layer will be added to (the mesh's decode), whose
// edges a spatial layer's contexts follow; null for planes of 0.
TextureCoefficients analyse_texture(const std::vector<float>& residual, int width, int height, int channels,
                                    TextureTransform transform = TextureTransform::Wavelet,
                                    const float* base = nullptr);

// Appends the layer's bytes for these step codes (one a channel) to `out`,
// as a file of `version` holds them (at least texture_version(t.transform)),
// and returns how many it appended.
size_t encode_texture(const TextureCoefficients& t, const std::vector<int>& steps, int version,
                      std::vector<uint8_t>& out);

// The transform a layer of a file of `version` names (Wavelet when it names
// none or one unknown, which decode_texture then reports).
TextureTransform texture_transform(const uint8_t* data, size_t size, int version);

// Adds the decoded layer of a file of `version` to `planes` (channels
// planes of width x height). A spatial layer's contexts come from the
// planes it is added to: `planes` as they are on entry, or `base` if given
// (a read at another size adds the layer to planes of 0). Fails with a
// message on a corrupt or truncated layer.
Status decode_texture(const uint8_t* data, size_t size, int version, int width, int height, int channels,
                      float* planes, const float* base = nullptr);

}  // namespace gtri
