#include "enc/texture_layer.h"

#include <cmath>
#include <stdexcept>

#include "common/planes.h"
#include "common/byte_io.h"
#include "format/container.h"
#include "format/payload.h"
#include "format/texture_coder.h"
#include "format/wedges.h"

namespace gtri {

namespace {

PlaneLayout layout_of(const Container& c) {
    PlaneLayout L = plan_layout(int(c.header.width), int(c.header.height), c.header.channels,
                                (c.header.flags & kFlagAlpha) ? c.header.channels - 1 : -1);
    L.ycocg = (c.header.flags & kFlagYCoCg) != 0;
    L.log_channels = c.header.log_channels;
    return L;
}

// What the decoder renders before it leaves the coded domain: the payload's
// spline plus the texture layer if there is one.
std::vector<float> decoded_planes(const std::vector<uint8_t>& file, PlaneLayout& L) {
    Container c;
    Status s = parse_container(file.data(), file.size(), c);
    if (!s) throw std::runtime_error(s.message);
    L = layout_of(c);
    Payload p;
    TriMesh mesh;
    Wedges wedges;
    s = read_payload(c.payload, c.payload_size, c.header.version, L.grid_w, L.grid_h, L.channels, p, mesh, &wedges);
    if (!s) throw std::runtime_error(s.message);
    std::vector<float> planes = render_payload(mesh, p, &wedges);
    if (c.texture) {
        s = decode_texture(c.texture, c.texture_size, L.grid_w, L.grid_h, L.channels, planes.data());
        if (!s) throw std::runtime_error(s.message);
    }
    return planes;
}

double psnr_of(const std::vector<float>& planes, const PlaneLayout& L, const EncodeInput& in) {
    const double mse = squared_error(planes, L, *in.image, in.pixel_type) /
                       (double(L.width) * double(L.height) * double(L.channels));
    return mse > 0 ? 10.0 * std::log10(1.0 / mse) : 99.0;
}

// The layer's step codes for a base code k: the Co plane of a YCoCg image
// a little coarser (its errors weigh 2 in the RGB error against 3 for Y and
// Cg: steps in proportion to 1 / sqrt of the weight, about 19 codes).
std::vector<int> steps_for(const PlaneLayout& L, int k) {
    std::vector<int> steps(size_t(L.channels), k);
    if (L.ycocg) steps[1] = std::min(k + 19, kMaxTextureStep);
    return steps;
}

// Bytes of an 'X' chunk around a body of n bytes.
size_t chunk_bytes(size_t n) { return 1 + varint_size(n) + n + 4; }

}  // namespace

double file_psnr(const std::vector<uint8_t>& file, const EncodeInput& in) {
    PlaneLayout L;
    const std::vector<float> planes = decoded_planes(file, L);
    return psnr_of(planes, L, in);
}

bool add_texture_layer(const std::vector<uint8_t>& mesh_file, const EncodeInput& in, size_t budget,
                       TextureTrial& out) {
    PlaneLayout L;
    const std::vector<float> base = decoded_planes(mesh_file, L);
    if (budget <= mesh_file.size() + chunk_bytes(16)) return false;
    const size_t room = budget - mesh_file.size();
    std::vector<float> residual = to_coded_planes(*in.image, L);
    for (size_t i = 0; i < residual.size(); ++i) residual[i] -= base[i];
    const TextureCoefficients t = analyse_texture(residual, L.grid_w, L.grid_h, L.channels);
    // The finest step whose chunk fits (the size falls as the step grows).
    int lo = 1, hi = kMaxTextureStep, best = 0;
    std::vector<uint8_t> bytes;
    while (lo <= hi) {
        const int mid = (lo + hi) / 2;
        bytes.clear();
        if (chunk_bytes(encode_texture(t, steps_for(L, mid), bytes)) <= room) {
            best = mid;
            hi = mid - 1;
        } else {
            lo = mid + 1;
        }
    }
    if (!best) return false;
    bytes.clear();
    out.texture_bytes = encode_texture(t, steps_for(L, best), bytes);
    out.file = with_texture_chunk(mesh_file, bytes);
    out.psnr = file_psnr(out.file, in);
    return true;
}

}  // namespace gtri
