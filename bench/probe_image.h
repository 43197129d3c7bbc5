// The probes' image loading: a file through OIIO into the codec's planar
// float Image, with the alpha channel's index (-1: none). Bench tools only.
#pragma once
#include <OpenImageIO/imagebuf.h>

#include <cstdio>
#include <vector>

#include "gtri/codec.h"

// Reads `buf` (already constructed on the file) into `img`; false, with the
// reason on stderr, if it cannot be read.
inline bool load_probe_image(OIIO::ImageBuf& buf, gtri::Image& img, int& alpha_channel) {
    if (!buf.read(0, 0, true, OIIO::TypeDesc::FLOAT)) {
        std::fprintf(stderr, "%s\n", buf.geterror().c_str());
        return false;
    }
    const OIIO::ImageSpec& spec = buf.spec();
    img.resize(spec.width, spec.height, spec.nchannels);
    std::vector<float> px(size_t(spec.width) * spec.height * spec.nchannels);
    buf.get_pixels(buf.roi(), OIIO::TypeDesc::FLOAT, px.data());
    for (int c = 0; c < spec.nchannels; ++c)
        for (size_t i = 0; i < size_t(spec.width) * spec.height; ++i) img.plane(c)[i] = px[i * spec.nchannels + c];
    alpha_channel = spec.alpha_channel;
    return true;
}
