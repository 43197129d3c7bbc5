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

void native_to_planar(const uint8_t* native, TypeDesc type, int w, int h, int nch, gtri::Image& out) {
    out.resize(w, h, nch);
    const size_t n = size_t(w) * size_t(h);
    for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < nch; ++c) {
            size_t k = i * size_t(nch) + size_t(c);
            float v;
            switch (type.basetype) {
            case TypeDesc::UINT8: v = native[k] / 255.0f; break;
            case TypeDesc::UINT16: {
                uint16_t u;
                std::memcpy(&u, native + 2 * k, 2);
                v = u / 65535.0f;
                break;
            }
            case TypeDesc::HALF: {
                Imath::half hv;
                std::memcpy(&hv, native + 2 * k, 2);
                v = float(hv);
                break;
            }
            default: std::memcpy(&v, native + 4 * k, 4); break;
            }
            out.plane(c)[i] = v;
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

// Rows [y0, y1) of the planes into interleaved samples of type T.
template <class T, class Convert>
void rows_to_native(const gtri::Image& in, int64_t y0, int64_t y1, uint8_t* native, Convert convert) {
    const size_t w = size_t(in.width), nch = size_t(in.channels);
    for (size_t c = 0; c < nch; ++c) {
        const float* src = in.plane(int(c));
        for (size_t y = size_t(y0); y < size_t(y1); ++y)
            for (size_t x = 0; x < w; ++x) {
                const T t = convert(src[y * w + x]);
                std::memcpy(native + ((y * w + x) * nch + c) * sizeof(T), &t, sizeof(T));
            }
    }
}
}  // namespace

void planar_to_native(const gtri::Image& in, TypeDesc type, std::vector<uint8_t>& native, int threads) {
    const size_t n = size_t(in.width) * size_t(in.height);
    native.resize(n * size_t(in.channels) * type.size());
    uint8_t* out = native.data();
    auto rows = [&](int64_t y0, int64_t y1) {
        switch (type.basetype) {
        case TypeDesc::UINT8:
            rows_to_native<uint8_t>(in, y0, y1, out, [](float v) { return uint8_t(round_unit(v, 255.0f)); });
            break;
        case TypeDesc::UINT16:
            rows_to_native<uint16_t>(in, y0, y1, out, [](float v) { return uint16_t(round_unit(v, 65535.0f)); });
            break;
        case TypeDesc::HALF:
            rows_to_native<Imath::half>(in, y0, y1, out,
                                        [](float v) { return Imath::half(std::clamp(v, -65504.0f, 65504.0f)); });
            break;
        default: rows_to_native<float>(in, y0, y1, out, [](float v) { return v; }); break;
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
