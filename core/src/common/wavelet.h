// The CDF 9/7 wavelet (JPEG 2000's irreversible filter) by lifting, on one
// float plane, with whole-sample symmetric extension at every border, so any
// size of at least 1 works. The texture layer (format/texture_coder.h)
// codes the mesh's residual in this basis.
//
// Layout after a forward transform of `levels` levels (Mallat): level l's
// low band LL is the top-left ceil(w/2^l) x ceil(h/2^l) corner; its detail
// bands sit beside it (HL right of LL, LH below, HH diagonal), as in
// band_rect().
#pragma once
#include <vector>

namespace gtri {

// The most levels the texture layer uses, and the levels an image of this
// size gets: as many as leave the coarsest band at least 8 samples a side
// (no more than kMaxWaveletLevels).
constexpr int kMaxWaveletLevels = 6;
int wavelet_levels(int w, int h);

struct BandRect {
    int x0 = 0, y0 = 0, w = 0, h = 0;
};
// Band b of a `levels`-level layout of a w x h plane: b = 0 is the coarsest
// LL; then for l = levels down to 1, three bands each: HL (1), LH (2), HH (3)
// of level l. Bands are coded in this order (coarse to fine).
int band_count(int levels);
BandRect band_rect(int w, int h, int levels, int b);
int band_level(int levels, int b);        // 1 = finest detail; levels for band 0 and the coarsest details
int band_orientation(int levels, int b);  // 0 LL, 1 HL, 2 LH, 3 HH

void forward_dwt97(float* plane, int w, int h, int levels);
void inverse_dwt97(float* plane, int w, int h, int levels);

// The synthesis basis's squared L2 norm for a coefficient of band b: the
// squared error a unit error there puts into the image (away from borders).
// Steps are scaled by 1/sqrt of it, so that every band trades error alike.
double band_energy(int levels, int b);

}  // namespace gtri
