// The structure stage on one image (enc/structure.h): its time on one core,
// the points and segments it finds, and optionally a picture of them over
// the image (2x, segments red, points green). For studying the stage and
// timing it (issue 37 asks <= 0.3 s at 512²).
//   usage: gtri_structure_probe image [overlay.png] [tolerance]
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "enc/coded_image.h"
#include "enc/structure.h"
#include "probe_image.h"

using namespace gtri;

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: %s image [overlay.png] [tolerance]\n", argv[0]);
        return 2;
    }
    OIIO::ImageBuf buf(argv[1]);
    Image img;
    EncodeInput in;
    if (!load_probe_image(buf, img, in.alpha_channel)) return 1;
    const OIIO::ImageSpec& spec = buf.spec();
    in.image = &img;
    const CodedImage coded(in, false, EncodeParams::Transfer::Auto);
    StructureParams sp;
    if (argc > 3) sp.tolerance = std::atof(argv[3]);
    const auto t0 = std::chrono::steady_clock::now();
    const Structure s = find_structure(coded.planes, coded.layout.grid_w, coded.layout.grid_h, sp);
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%s: %zu points, %zu segments, %.3f s\n", argv[1], s.points.size(), s.segments.size(), sec);
    if (argc > 2) {
        OIIO::ImageBuf rgb = OIIO::ImageBufAlgo::channels(buf, 3, spec.nchannels >= 3 ? std::vector<int>{0, 1, 2}
                                                                                      : std::vector<int>{0, 0, 0});
        OIIO::ImageBuf big = OIIO::ImageBufAlgo::resize(rgb, "box", 0,
                                                        OIIO::ROI(0, 2 * spec.width, 0, 2 * spec.height, 0, 1, 0, 3));
        const float red[3] = {1, 0, 0}, green[3] = {0, 1, 0};
        for (const auto& seg : s.segments) {
            const Point& a = s.points[size_t(seg[0])];
            const Point& b = s.points[size_t(seg[1])];
            OIIO::ImageBufAlgo::render_line(big, 2 * a[0], 2 * a[1], 2 * b[0], 2 * b[1], red);
        }
        for (const Point& p : s.points) OIIO::ImageBufAlgo::render_box(big, 2 * p[0] - 1, 2 * p[1] - 1, 2 * p[0] + 1, 2 * p[1] + 1, green);
        if (!big.write(argv[2])) std::fprintf(stderr, "%s\n", big.geterror().c_str());
    }
    return 0;
}
