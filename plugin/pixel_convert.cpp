#include "pixel_convert.h"

#include <Imath/half.h>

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

void planar_to_native(const gtri::Image& in, TypeDesc type, std::vector<uint8_t>& native) {
    const size_t n = size_t(in.width) * size_t(in.height);
    const int nch = in.channels;
    native.resize(n * size_t(nch) * type.size());
    for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < nch; ++c) {
            size_t k = i * size_t(nch) + size_t(c);
            float v = in.plane(c)[i];
            switch (type.basetype) {
            case TypeDesc::UINT8:
                native[k] = uint8_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
                break;
            case TypeDesc::UINT16: {
                uint16_t u = uint16_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 65535.0f));
                std::memcpy(native.data() + 2 * k, &u, 2);
                break;
            }
            case TypeDesc::HALF: {
                Imath::half hv(std::clamp(v, -65504.0f, 65504.0f));
                std::memcpy(native.data() + 2 * k, &hv, 2);
                break;
            }
            default: std::memcpy(native.data() + 4 * k, &v, 4); break;
            }
        }
}

}  // namespace gtri_plugin
