// Planes of one size added into planes of another: the texture layer
// (format/texture_coder.h) of a read at another size than the file's.
// Smaller: each output pixel adds the plain mean of the source pixels whose
// centres lie in its closed footprint, the rule of box_raster.h (OIIO's box
// filter), so a level's texture is what the level-0 texture box-filters to.
// Larger in either direction: bilinear interpolation at the output pixel
// centres, the borders clamped.
#pragma once

namespace gtri {

void add_resampled(const float* src, int src_w, int src_h, int channels, int out_w, int out_h, float* dst);

}  // namespace gtri
