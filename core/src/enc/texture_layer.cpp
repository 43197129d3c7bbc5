#include "enc/texture_layer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/planes.h"
#include "common/byte_io.h"
#include "enc/coded_image.h"
#include "format/container.h"
#include "format/palette_coder.h"
#include "format/payload.h"
#include "format/texture_coder.h"
#include "format/wedges.h"

namespace gtri {

namespace {

// What the decoder renders before it leaves the coded domain: the payload's
// spline plus the texture layer if there is one, or the palette layer's
// pixels.
std::vector<float> decoded_planes(const std::vector<uint8_t>& file, PlaneLayout& L) {
    Container c;
    Status s = parse_container(file.data(), file.size(), c);
    if (!s) throw std::runtime_error(s.message);
    L = plane_layout_of(c.header);
    Payload p;
    TriMesh mesh;
    Wedges wedges;
    s = read_payload(c.payload, c.payload_size, c.header.version, L.grid_w, L.grid_h, L.channels, p, mesh, &wedges);
    if (!s) throw std::runtime_error(s.message);
    if (c.palette) {
        // (The palette layer sets every pixel, whatever the mesh renders.)
        Image painted;
        allocate_image(painted, L.width, L.height, L.channels);
        s = decode_palette(c.palette, c.palette_size, c.header.version, L.width, L.height, L.channels, &painted);
        if (!s) throw std::runtime_error(s.message);
        return to_coded_planes(painted, L);
    }
    std::vector<float> planes = render_payload(mesh, p, &wedges);
    if (c.texture) {
        s = decode_texture(c.texture, c.texture_size, c.header.version, L.grid_w, L.grid_h, L.channels, planes.data());
        if (!s) throw std::runtime_error(s.message);
    }
    return planes;
}

double psnr_of(const std::vector<float>& planes, const PlaneLayout& L, const EncodeInput& in) {
    const double mse = squared_error(planes, L, *in.image, channel_types_of(in)) /
                       (double(L.width) * double(L.height) * double(L.channels));
    return mse > 0 ? 10.0 * std::log10(1.0 / mse) : 99.0;
}

// Bytes of an 'X' chunk around a body of n bytes.
size_t chunk_bytes(size_t n) { return 1 + varint_size(n) + n + 4; }

// A mesh file's decode and the transform of what it leaves of the image:
// what every layer over that mesh is coded from and measured against.
struct MeshResidual {
    PlaneLayout layout;
    std::vector<float> base;  // the mesh's coded planes
    TextureCoefficients coefficients;
    int version = 0;  // of the file with the layer
};

MeshResidual mesh_residual(const std::vector<uint8_t>& mesh_file, const EncodeInput& in, TextureTransform transform) {
    MeshResidual r;
    r.base = decoded_planes(mesh_file, r.layout);
    std::vector<float> residual = to_coded_planes(*in.image, r.layout);
    for (size_t i = 0; i < residual.size(); ++i) residual[i] -= r.base[i];
    r.coefficients =
        analyse_texture(residual, r.layout.grid_w, r.layout.grid_h, r.layout.channels, transform, r.base.data());
    r.version = version_with_texture(mesh_file, texture_version(transform));
    return r;
}

// The PSNR of the mesh's planes plus the layer `bytes`, as the decoder makes them.
double psnr_with_layer(const MeshResidual& r, const std::vector<uint8_t>& bytes, const EncodeInput& in) {
    const PlaneLayout& L = r.layout;
    std::vector<float> planes = r.base;
    if (!decode_texture(bytes.data(), bytes.size(), r.version, L.grid_w, L.grid_h, L.channels, planes.data()))
        throw std::runtime_error("the texture layer does not decode");
    return psnr_of(planes, L, in);
}

}  // namespace

std::vector<int> texture_steps(const PlaneLayout& L, int k) {
    std::vector<int> steps(size_t(L.channels), k);
    if (L.ycocg) steps[1] = std::min(k + 19, kMaxTextureStep);
    return steps;
}

double file_psnr(const std::vector<uint8_t>& file, const EncodeInput& in) {
    PlaneLayout L;
    const std::vector<float> planes = decoded_planes(file, L);
    return psnr_of(planes, L, in);
}

bool add_texture_layer(const std::vector<uint8_t>& mesh_file, const EncodeInput& in, size_t budget,
                       TextureTransform transform, TextureTrial& out) {
    if (budget <= mesh_file.size() + chunk_bytes(16)) return false;
    const size_t room = budget - mesh_file.size();
    const MeshResidual r = mesh_residual(mesh_file, in, transform);
    const PlaneLayout& L = r.layout;
    const TextureCoefficients& t = r.coefficients;
    // The finest step whose chunk fits. Sizes fall with the step code about
    // exponentially (log2 of the size by about 1 every 40 codes at these
    // rates), so each probe aims where the line through the last two probes
    // (in log size) meets the room, inside the bracket; where that would not
    // shrink it, the bracket's middle. Four to six encodes, not a bisection's
    // twelve.
    int bad = 0, good = kMaxTextureStep + 1;  // the largest code known not to fit, the smallest known to
    std::vector<uint8_t> bytes, good_bytes;
    double last_k = -1, last_log = 0;
    int k = 1408;  // 2^-10
    const double target = std::log2(double(room) * 0.99);
    while (good - bad > 1) {
        k = std::clamp(k, bad + 1, good - 1);
        bytes.clear();
        const size_t n = chunk_bytes(encode_texture(t, texture_steps(L, k), r.version, bytes));
        const double log_n = std::log2(double(n));
        if (n <= room) {
            good = k;
            good_bytes.swap(bytes);
        } else {
            bad = k;
        }
        const double slope = last_k >= 0 && last_k != k && last_log != log_n ? (log_n - last_log) / (k - last_k)
                                                                              : -1.0 / 40.0;
        last_k = k;
        last_log = log_n;
        double next = slope < 0 ? k + (target - log_n) / slope : -1;
        // (Aimed at the fitting side of the room's code, so that the bracket closes from both ends.)
        next = n <= room ? std::floor(next) : std::ceil(next);
        if (!(next > bad && next < good) || good - bad <= 4) next = bad + (good - bad) / 2;
        k = int(next);
    }
    if (good > kMaxTextureStep) return false;
    bytes.swap(good_bytes);
    out.texture_bytes = bytes.size();
    out.file = with_texture_chunk(mesh_file, bytes, r.version);
    // (The mesh's planes plus the layer: the mesh is not decoded again.)
    out.psnr = psnr_with_layer(r, bytes, in);
    return true;
}

bool add_texture_layer_for_quality(const std::vector<uint8_t>& mesh_file, const EncodeInput& in, double floor_psnr,
                                   TextureTrial& out) {
    const MeshResidual r = mesh_residual(mesh_file, in, TextureTransform::Wavelet);
    auto trial = [&](int k, std::vector<uint8_t>& bytes) {
        bytes.clear();
        encode_texture(r.coefficients, texture_steps(r.layout, k), r.version, bytes);
        return psnr_with_layer(r, bytes, in);
    };
    // The coarsest step that reaches the floor (the PSNR falls as the step
    // grows, near enough for a bisection: what it finds is checked).
    int lo = 1, hi = kMaxTextureStep, best = 0;
    std::vector<uint8_t> bytes, best_bytes;
    double best_psnr = 0;
    while (lo <= hi) {
        const int mid = (lo + hi) / 2;
        const double p = trial(mid, bytes);
        if (p >= floor_psnr) {
            best = mid;
            best_psnr = p;
            best_bytes.swap(bytes);
            lo = mid + 1;
        } else {
            hi = mid - 1;
        }
    }
    if (!best) return false;
    out.texture_bytes = best_bytes.size();
    out.file = with_texture_chunk(mesh_file, best_bytes, r.version);
    out.psnr = best_psnr;
    return true;
}

}  // namespace gtri
