#include "enc/flat_blocks.h"

#include <cstddef>

namespace gtri {

namespace {

bool block_is_flat(const Image& img, int bx, int by) {
    const size_t w = size_t(img.width);
    for (int c = 0; c < img.channels; ++c) {
        const float* p = img.plane(c) + size_t(by) * kFlatBlockSide * w + size_t(bx) * kFlatBlockSide;
        const float v = p[0];
        for (int y = 0; y < kFlatBlockSide; ++y)
            for (int x = 0; x < kFlatBlockSide; ++x)
                if (p[size_t(y) * w + size_t(x)] != v) return false;
    }
    return true;
}

}  // namespace

double flat_block_share(const Image& img) {
    const int nx = img.width / kFlatBlockSide, ny = img.height / kFlatBlockSide;
    if (nx <= 0 || ny <= 0 || img.channels <= 0) return 0.0;
    size_t flat = 0;
    for (int by = 0; by < ny; ++by)
        for (int bx = 0; bx < nx; ++bx)
            if (block_is_flat(img, bx, by)) ++flat;
    return double(flat) / (double(nx) * double(ny));
}

}  // namespace gtri
