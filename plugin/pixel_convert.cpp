#include "pixel_convert.h"

#include <Imath/half.h>
#include <OpenImageIO/parallel.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace gtri_plugin {
using OIIO::TypeDesc;

TypeDesc native_type_for(TypeDesc t) {
    switch (t.basetype) {
    case TypeDesc::UINT8:
    case TypeDesc::INT8: return TypeDesc::UINT8;
    case TypeDesc::UINT16:
    case TypeDesc::INT16:
    case TypeDesc::UINT32:
    case TypeDesc::INT32:
    case TypeDesc::UINT64:
    case TypeDesc::INT64: return TypeDesc::UINT16;
    case TypeDesc::HALF: return TypeDesc::HALF;
    default: return TypeDesc::FLOAT;
    }
}

gtri::PixelType pixel_type_of(TypeDesc t) {
    switch (t.basetype) {
    case TypeDesc::UINT8: return gtri::PixelType::UInt8;
    case TypeDesc::UINT16: return gtri::PixelType::UInt16;
    case TypeDesc::HALF: return gtri::PixelType::Half;
    default: return gtri::PixelType::Float;
    }
}

TypeDesc typedesc_of(gtri::PixelType p) {
    switch (p) {
    case gtri::PixelType::UInt8: return TypeDesc::UINT8;
    case gtri::PixelType::UInt16: return TypeDesc::UINT16;
    case gtri::PixelType::Half: return TypeDesc::HALF;
    default: return TypeDesc::FLOAT;
    }
}

std::vector<TypeDesc> channel_formats(const OIIO::ImageSpec& spec) {
    if (int(spec.channelformats.size()) == spec.nchannels) return spec.channelformats;
    return std::vector<TypeDesc>(size_t(std::max(spec.nchannels, 0)), spec.format);
}

void set_native_formats(OIIO::ImageSpec& spec) {
    std::vector<TypeDesc> types = channel_formats(spec);
    gtri::PixelType widest = gtri::PixelType::UInt8;
    bool mixed = false;
    for (TypeDesc& t : types) {
        t = native_type_for(t);
        widest = std::max(widest, pixel_type_of(t));
        mixed |= t != types[0];
    }
    if (types.empty()) return;
    spec.set_format(typedesc_of(widest));
    spec.channelformats.clear();
    if (mixed) spec.channelformats = types;
}

namespace {
// Byte offset of each channel's sample within a pixel, and the pixel's size.
size_t sample_offsets(const std::vector<TypeDesc>& types, std::vector<size_t>& offsets) {
    offsets.clear();
    size_t at = 0;
    for (TypeDesc t : types) {
        offsets.push_back(at);
        at += t.size();
    }
    return at;
}
}  // namespace

void native_to_planar(const uint8_t* native, const std::vector<TypeDesc>& types, int w, int h, gtri::Image& out) {
    const int nch = int(types.size());
    out.resize(w, h, nch);
    std::vector<size_t> offsets;
    const size_t pixel = sample_offsets(types, offsets);
    const size_t n = size_t(w) * size_t(h);
    for (int c = 0; c < nch; ++c) {
        float* dst = out.plane(c);
        const uint8_t* src = native + offsets[size_t(c)];
        for (size_t i = 0; i < n; ++i, src += pixel) {
            float v;
            switch (types[size_t(c)].basetype) {
            case TypeDesc::UINT8: v = *src / 255.0f; break;
            case TypeDesc::UINT16: {
                uint16_t u;
                std::memcpy(&u, src, 2);
                v = u / 65535.0f;
                break;
            }
            case TypeDesc::HALF: {
                Imath::half hv;
                std::memcpy(&hv, src, 2);
                v = float(hv);
                break;
            }
            default: std::memcpy(&v, src, 4); break;
            }
            dst[i] = v;
        }
    }
}

namespace {
// lround(clamp(v, 0, 1) * quantum), as the encoder rounds when it measures
// the PSNR of a file read back in an integer type (planes.cpp), without the
// libm call: for 0 <= x < 2^24 the integer part and x minus it are exact.
// (NaN goes to 0: converting it to an integer is undefined.)
inline uint32_t round_unit(float v, float quantum) {
    const float x = (v > 0.0f ? std::min(v, 1.0f) : 0.0f) * quantum;
    const uint32_t i = uint32_t(x);
    return i + (x - float(i) >= 0.5f ? 1u : 0u);
}

// Rows [y0, y1) of plane c into its samples (type T) of the interleaved pixels.
template <class T, class Convert>
void rows_to_native(const gtri::Image& in, int c, int64_t y0, int64_t y1, uint8_t* native, size_t pixel,
                    Convert convert) {
    const size_t w = size_t(in.width);
    const float* src = in.plane(c);
    for (size_t y = size_t(y0); y < size_t(y1); ++y)
        for (size_t x = 0; x < w; ++x) {
            const T t = convert(src[y * w + x]);
            std::memcpy(native + (y * w + x) * pixel, &t, sizeof(T));
        }
}
}  // namespace

void planar_to_native(const gtri::Image& in, const std::vector<TypeDesc>& types, std::vector<uint8_t>& native,
                      int threads) {
    const size_t n = size_t(in.width) * size_t(in.height);
    std::vector<size_t> offsets;
    const size_t pixel = sample_offsets(types, offsets);
    native.resize(n * pixel);
    auto rows = [&](int64_t y0, int64_t y1) {
        for (int c = 0; c < in.channels; ++c) {
            uint8_t* out = native.data() + offsets[size_t(c)];
            switch (types[size_t(c)].basetype) {
            case TypeDesc::UINT8:
                rows_to_native<uint8_t>(in, c, y0, y1, out, pixel, [](float v) { return uint8_t(round_unit(v, 255.0f)); });
                break;
            case TypeDesc::UINT16:
                rows_to_native<uint16_t>(in, c, y0, y1, out, pixel,
                                         [](float v) { return uint16_t(round_unit(v, 65535.0f)); });
                break;
            case TypeDesc::HALF:
                rows_to_native<Imath::half>(in, c, y0, y1, out, pixel,
                                            [](float v) { return Imath::half(std::clamp(v, -65504.0f, 65504.0f)); });
                break;
            default: rows_to_native<float>(in, c, y0, y1, out, pixel, [](float v) { return v; }); break;
            }
        }
    };
    // Rows are independent; below a megapixel the pool's hand-off costs
    // more than it saves.
    if (threads == 1 || n < (size_t(1) << 20)) {
        rows(0, in.height);
        return;
    }
    OIIO::parallel_for_chunked(0, in.height, 0, rows, OIIO::paropt(std::max(threads, 0)));
}

}  // namespace gtri_plugin
