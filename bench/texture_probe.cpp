// The texture layer's trade, measured outside the file: a mesh at a share
// of the rate (without a layer of its own), its residual coded in the rest
// by the wavelet or spatially, the 8-bit PSNR.
// gtri_texture_probe IMAGE BPP [SHARES, e.g. 0,0.25,0.5,1] [EFFORT] [wavelet|spatial]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "common/planes.h"
#include "enc/texture_layer.h"
#include "format/texture_coder.h"
#include "gtri/codec.h"
#include "probe_image.h"

using namespace gtri;


static double psnr8(const Image& a, const Image& b) {
    double se = 0;
    for (size_t i = 0; i < a.data.size(); ++i) {
        auto q = [](float v) { return std::round(std::min(1.0f, std::max(0.0f, v)) * 255.0f); };
        const double d = q(a.data[i]) - q(b.data[i]);
        se += d * d;
    }
    const double mse = se / double(a.data.size());
    return mse <= 0 ? 99.0 : 10 * std::log10(255.0 * 255.0 / mse);
}

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: %s IMAGE BPP [SHARES] [EFFORT]\n", argv[0]);
        return 2;
    }
    OIIO::ImageBuf buf(argv[1]);
    Image img;
    int alpha = -1;
    if (!load_probe_image(buf, img, alpha)) return 1;
    const double bpp = std::atof(argv[2]);
    std::string shares = argc > 3 ? argv[3] : "0,0.25,0.5,1";
    const int effort = argc > 4 ? std::atoi(argv[4]) : 1;
    const TextureTransform transform =
        argc > 5 && std::string(argv[5]) == "spatial" ? TextureTransform::Spatial : TextureTransform::Wavelet;
    const int version = texture_version(transform);
    const size_t budget = size_t(bpp * img.width * img.height / 8.0);
    PlaneLayout L = plan_layout(img.width, img.height, img.channels, alpha);
    const std::vector<float> ref = to_coded_planes(img, L);
    std::stringstream ss(shares);
    std::string item;
    while (std::getline(ss, item, ',')) {
        const double share = std::atof(item.c_str());
        auto t0 = std::chrono::steady_clock::now();
        std::vector<float> base(ref.size(), 0.0f);
        size_t mesh_bytes = 0;
        if (share > 0) {
            EncodeInput in;
            in.image = &img;
            in.alpha_channel = alpha;
            EncodeParams p;
            p.target_bpp = bpp * share;
            p.effort = effort;
            p.texture = false;
            std::vector<uint8_t> file;
            Status s = encode(in, p, file);
            if (!s) {
                std::fprintf(stderr, "%s\n", s.message.c_str());
                return 1;
            }
            mesh_bytes = file.size();
            Image dec;
            FileInfo info;
            s = decode(file.data(), file.size(), dec, info);
            if (!s) return 1;
            base = to_coded_planes(dec, L);
        }
        auto t1 = std::chrono::steady_clock::now();
        std::vector<float> residual(ref.size());
        for (size_t i = 0; i < ref.size(); ++i) residual[i] = ref[i] - base[i];
        const TextureCoefficients t = analyse_texture(residual, L.grid_w, L.grid_h, L.channels, transform, base.data());
        // The finest step (smallest code) whose layer fits.
        const size_t room = budget > mesh_bytes + 8 ? budget - mesh_bytes - 8 : 0;
        int lo = 1, hi = kMaxTextureStep, best = 0;
        std::vector<uint8_t> bytes;
        while (lo <= hi && room > 0) {
            const int mid = (lo + hi) / 2;
            bytes.clear();
            const std::vector<int> steps = texture_steps(L, mid);
            if (encode_texture(t, steps, version, bytes) <= room) {
                best = mid;
                hi = mid - 1;
            } else {
                lo = mid + 1;
            }
        }
        bytes.clear();
        size_t tex = 0;
        std::vector<float> out = base;
        if (best) {
            tex = encode_texture(t, texture_steps(L, best), version, bytes);
            Status s = decode_texture(bytes.data(), bytes.size(), version, L.grid_w, L.grid_h, L.channels, out.data());
            if (!s) {
                std::fprintf(stderr, "%s\n", s.message.c_str());
                return 1;
            }
        }
        auto t2 = std::chrono::steady_clock::now();
        Image rec;
        from_coded_planes(out, L, rec);
        std::printf("share %.2f mesh %zu texture %zu (step %d) total %.4f bpp psnr %.2f  mesh %.2fs texture %.2fs\n",
                    share, mesh_bytes, tex, best, double(mesh_bytes + tex) * 8.0 / (img.width * img.height),
                    psnr8(img, rec), std::chrono::duration<double>(t1 - t0).count(),
                    std::chrono::duration<double>(t2 - t1).count());
    }
    return 0;
}
