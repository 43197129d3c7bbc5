// One encode through the C++ API with its statistics: where the bits go
// (positions, connectivity, values, sharp edges), PSNR and time. For
// studying the coder, not a benchmark of record (see rd_bench.py).
//   usage: gtri_encode_probe image bpp [mesh auto|adaptive|geodesic|delaunay] [edges 0|1] [threads]
//          [vertices N quality Q alpha A effort E shift S]   (bpp 0 with vertices N: an exact vertex count;
//          shift: the vertex lattice, -1 the encoder's choice)
#include <OpenImageIO/imagebuf.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "gtri/codec.h"
#include "probe_image.h"

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: %s image bpp [auto|adaptive|geodesic|delaunay] [edges 0|1] [threads]\n", argv[0]);
        return 2;
    }
    OIIO::ImageBuf buf(argv[1]);
    gtri::Image img;
    gtri::EncodeInput in;
    if (!load_probe_image(buf, img, in.alpha_channel)) return 1;
    const OIIO::ImageSpec& spec = buf.spec();
    in.image = &img;
    gtri::EncodeParams p;
    p.target_bpp = std::atof(argv[2]);
    if (argc > 3) {
        const char* m = argv[3];
        p.mesh = !std::strcmp(m, "adaptive")   ? gtri::MeshMode::Adaptive
                 : !std::strcmp(m, "geodesic") ? gtri::MeshMode::Geodesic
                 : !std::strcmp(m, "delaunay") ? gtri::MeshMode::Delaunay
                                               : gtri::MeshMode::Auto;
    }
    if (argc > 4) p.edges = std::atoi(argv[4]) != 0;
    if (argc > 5) p.threads = std::atoi(argv[5]);
    if (argc > 6) p.vertices = std::atoi(argv[6]);
    if (argc > 7) p.quality = std::atoi(argv[7]);
    if (argc > 8) p.anisotropy = std::atof(argv[8]);
    if (argc > 9) p.effort = std::atoi(argv[9]);
    if (argc > 10) p.position_shift = std::atoi(argv[10]);
    std::vector<uint8_t> file;
    gtri::EncodeStats st;
    auto t0 = std::chrono::steady_clock::now();
    gtri::Status s = gtri::encode(in, p, file, &st);
    double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!s) {
        std::fprintf(stderr, "%s\n", s.message.c_str());
        return 1;
    }
    const double V = st.vertices;
    std::printf("%s bpp %.4f psnr %.2f vertices %u unknowns %u sharp %zu time %.2fs flips %u fallback %d repairs %u\n",
                argv[1], 8.0 * double(st.bytes) / (double(spec.width) * spec.height), st.psnr, st.vertices,
                st.unknowns, st.mesh.sharp_edges.size(), sec, st.flips, int(st.mesh_fallback), st.repairs);
    std::printf("  lines %zu (%zu bits) lattice shift %d\n", st.mesh.line_edges.size(), st.line_bits, st.position_shift);
    std::printf("  bits/vertex: positions %.2f connectivity %.2f values %.2f sharp %.2f (total payload %.1f)\n",
                double(st.position_bits) / V, double(st.connectivity_bits) / V, double(st.coefficient_bits) / V,
                double(st.sharp_edge_bits) / V,
                double(st.position_bits + st.connectivity_bits + st.coefficient_bits + st.sharp_edge_bits) / V);
    return 0;
}
