// Fast marching benchmark: stencil construction and one full propagation on
// the camera metric at 512^2, 1024^2 and 2048^2 (camera upscaled), and
// anisotropic farthest point sampling with 1000 and 5000 seeds at 512^2.
// Also the accuracy against the exact distance of constant metrics (ratios
// 1, 10, 100 at four angles, 201² and 401²). One thread. Prints Markdown.
//   usage: gtri_fm_bench path/to/camera.png
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "geodesic/fast_marching.h"
#include "geodesic/fm_accuracy.h"
#include "geodesic/metric.h"
#include "geodesic/sampling.h"

using namespace gtri;
using Clock = std::chrono::steady_clock;

static double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

static std::vector<float> load_gray(const char* path, int n) {
    OIIO::ImageBuf src(path);
    OIIO::ImageBuf sized = OIIO::ImageBufAlgo::resize(src, "", 0, OIIO::ROI(0, n, 0, n, 0, 1, 0, 1));
    std::vector<float> px(size_t(n) * n);
    sized.get_pixels(OIIO::ROI(0, n, 0, n, 0, 1, 0, 1), OIIO::TypeDesc::FLOAT, px.data());
    return px;
}

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: %s camera.png\n", argv[0]);
        return 2;
    }
    MetricParams mp;  // the paper's: sigma 5 px, alpha 0.75; anisotropy clamped at 100
    std::printf("| grid | stencils (s) | one full propagation (s) | solves per pixel |\n|---|---|---|---|\n");
    double prev = 0;
    std::vector<std::pair<double, double>> growth;
    for (int n : {512, 1024, 2048}) {
        std::vector<float> img = load_gray(argv[1], n);
        MetricField m = make_metric({img.data()}, n, n, mp);
        auto t0 = Clock::now();
        GeodesicEngine e(m);
        double build = seconds_since(t0);
        t0 = Clock::now();
        e.add_seed((n / 2) * n + n / 2, 0);
        double march = seconds_since(t0);
        std::printf("| %d² | %.3f | %.3f | %.2f |\n", n, build, march, double(e.solves()) / (double(n) * n));
        growth.push_back({std::log(double(n) * n), std::log(build + march)});
        prev = march;
    }
    (void)prev;
    // Growth exponent of stencils + marching in the pixel count N (N log N ~ 1.05-1.1).
    double slope = (growth.back().second - growth.front().second) / (growth.back().first - growth.front().first);
    std::printf("\nGrowth exponent in pixel count (stencils + marching, 512² to 2048²): %.2f\n\n", slope);
    std::vector<float> img = load_gray(argv[1], 512);
    MetricField m = make_metric({img.data()}, 512, 512, mp);
    std::printf("| FPS at 512² | seconds (incl. stencils) | local solves / full propagation |\n|---|---|---|\n");
    for (int seeds : {1000, 5000}) {
        auto t0 = Clock::now();
        GeodesicEngine e(m);
        farthest_point_sampling(e, {0, 511, 511 * 512, 512 * 512 - 1}, seeds);
        double t = seconds_since(t0);
        std::printf("| %d seeds | %.3f | %.1f |\n", seeds, t, double(e.solves()) / (2.0 * 512 * 512));
    }
    std::printf("\n| eigenvalue ratio | angle | mean rel. error 201² | max 201² | mean 401² | 401²/201² |\n"
                "|---|---|---|---|---|---|\n");
    for (double ratio : {1.0, 10.0, 100.0})
        for (double angle : {0.0, 22.5, 30.0, 45.0}) {
            Tensor2 H = rotated_tensor(1.0, ratio, angle);
            DistanceError coarse = constant_metric_error(201, H), fine = constant_metric_error(401, H);
            std::printf("| %g | %g° | %.2f%% | %.1f%% | %.2f%% | %.2f |\n", ratio, angle, 100 * coarse.mean,
                        100 * coarse.max, 100 * fine.mean, fine.mean / coarse.mean);
        }
    return 0;
}
