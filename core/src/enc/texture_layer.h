// The texture layer's encoder stage (format version 12, its spatial
// transform 14; the layer itself: format/texture_coder.h). Under a rate,
// after the mesh search: the same budget spent as a mesh plus the
// wavelet-coded (or spatially coded) residual of its spline,
// with the mesh over a share of the budget (none: four corners and the
// image's mean plane, the photograph's best), the layer filling the rest at
// the finest step that fits; the file with the highest PSNR is kept, the
// mesh-only file among them, so no image gets worse. Under a quality the
// same over four corners: the smallest file in the quality's window.
// docs/ENCODER.md, "The texture layer".
#pragma once
#include <cstdint>
#include <vector>

#include "common/planes.h"
#include "format/texture_coder.h"
#include "gtri/codec.h"

namespace gtri {

// How one layer over one mesh file came out.
struct TextureTrial {
    std::vector<uint8_t> file;  // the mesh file with its 'X' chunk
    double psnr = 0;            // of the whole file's decode, as EncodeStats::psnr
    size_t texture_bytes = 0;
};

// The layer's step codes for a base code k: the Co plane of a YCoCg image
// a little coarser (its errors weigh 2 in the RGB error against 3 for Y and
// Cg: steps in proportion to 1 / sqrt of the weight, about 19 codes).
std::vector<int> texture_steps(const PlaneLayout& L, int k);

// The PSNR (EncodeStats::psnr's: peak 1, the file's pixel type) of a file
// against the image it was encoded from.
double file_psnr(const std::vector<uint8_t>& file, const EncodeInput& in);

// `mesh_file` with the finest texture layer of `transform` that keeps the
// whole within `budget` bytes; false when not even the coarsest step fits.
bool add_texture_layer(const std::vector<uint8_t>& mesh_file, const EncodeInput& in, size_t budget,
                       TextureTransform transform, TextureTrial& out);

// Under a quality: `mesh_file` with the coarsest texture layer whose
// decode reaches `floor_psnr` (so the smallest such file the layer gives);
// false when not even the finest step reaches it.
bool add_texture_layer_for_quality(const std::vector<uint8_t>& mesh_file, const EncodeInput& in, double floor_psnr,
                                   TextureTrial& out);

}  // namespace gtri
