// The codec's own decode time, without an image tool around it: reads a
// .gtri file into memory and times gtri::decode (best of `repeats` runs).
// speed_bench.py reports it beside the decode through oiiotool, whose
// start-up and image writing dominate at small sizes. With a MIP level k
// > 0 it times parse + render_resampled at that level's size instead (what
// the reader does for level k), and the render alone, beside the full
// decode.
//   usage: gtri_decode_probe file.gtri [repeats] [level]
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <vector>

#include "gtri/codec.h"

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: %s file.gtri [repeats] [level]\n", argv[0]);
        return 2;
    }
    std::ifstream f(argv[1], std::ios::binary);
    if (!f) {
        std::fprintf(stderr, "%s: cannot open %s\n", argv[0], argv[1]);
        return 1;
    }
    const std::vector<uint8_t> file((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
    double best = 1e30;
    gtri::FileInfo info;
    for (int r = 0; r < repeats; ++r) {
        // A fresh image each run, as a program decoding one file has: its
        // allocation and first touch are part of the decode.
        gtri::Image img;
        const auto t0 = std::chrono::steady_clock::now();
        gtri::Status s = gtri::decode(file.data(), file.size(), img, info);
        const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (!s) {
            std::fprintf(stderr, "%s: %s\n", argv[1], s.message.c_str());
            return 1;
        }
        best = std::min(best, t);
    }
    std::printf("%s %dx%dx%d vertices %u decode %.4f s", argv[1], info.width, info.height, info.channels,
                info.vertices, best);
    const int level = argc > 3 ? std::atoi(argv[3]) : 0;
    if (level > 0 && level < 31) {
        const int w = int((int64_t(info.width) + (int64_t(1) << level) - 1) >> level);
        const int h = int((int64_t(info.height) + (int64_t(1) << level) - 1) >> level);
        double best_level = 1e30, best_render = 1e30;
        for (int r = 0; r < repeats; ++r) {
            gtri::Image img;
            gtri::ParsedFilePtr parsed;
            const auto t0 = std::chrono::steady_clock::now();
            gtri::Status s = gtri::parse(file.data(), file.size(), parsed);
            const auto t1 = std::chrono::steady_clock::now();
            if (s) s = gtri::render_resampled(*parsed, w, h, img);
            const auto t2 = std::chrono::steady_clock::now();
            if (!s) {
                std::fprintf(stderr, "%s: %s\n", argv[1], s.message.c_str());
                return 1;
            }
            best_level = std::min(best_level, std::chrono::duration<double>(t2 - t0).count());
            best_render = std::min(best_render, std::chrono::duration<double>(t2 - t1).count());
        }
        // (The render alone is what a reader pays for each further level:
        // the plugin parses a file once.)
        std::printf(" level %d %dx%d %.4f s (render %.4f s)", level, w, h, best_level, best_render);
    }
    std::printf("\n");
    return 0;
}
