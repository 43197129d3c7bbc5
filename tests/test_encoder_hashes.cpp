// The encoder's safety net: small crops of corpus images encoded in every
// mesh mode and effort, with and without sharp edges, lines, snaps and the
// vertex lattice, under a rate, a quality, a vertex count and the default,
// each file's hash compared with the one recorded in encoder_hashes.txt.
// A restructuring of the encoder must keep every byte; a change meant to
// alter the files records them again, in its own commit:
//   GTRI_RECORD_HASHES=1 build/tests/gtri_unit_tests --gtest_filter='EncoderHashes.*'
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "gtri/codec.h"
#include "test_util.h"

using namespace gtri;

#ifndef GTRI_HASH_FILE
#error "GTRI_HASH_FILE must name tests/encoder_hashes.txt"
#endif

namespace {

uint64_t fnv1a(const std::vector<uint8_t>& bytes) {
    uint64_t h = 1469598103934665603ull;
    for (uint8_t b : bytes) h = (h ^ b) * 1099511628211ull;
    return h;
}

struct Setting {
    const char* name;
    EncodeParams params;
};

std::vector<Setting> settings() {
    auto with = [](auto&& f) {
        EncodeParams p;
        f(p);
        return p;
    };
    // (The settings of one mesh feature turn the palette off: pic5's crop at
    // 0.4 bpp is a reduced palette, which would hide the mesh they test.)
    return {
        {"default", EncodeParams()},
        {"bpp0.4", with([](EncodeParams& p) { p.target_bpp = 0.4; })},
        {"bpp0.4-e2", with([](EncodeParams& p) { p.target_bpp = 0.4; p.effort = 2; p.palette = false; })},
        {"bpp0.4-e1", with([](EncodeParams& p) { p.target_bpp = 0.4; p.effort = 1; p.palette = false; })},
        {"bpp0.12", with([](EncodeParams& p) { p.target_bpp = 0.12; })},
        {"bpp0.12-e2", with([](EncodeParams& p) { p.target_bpp = 0.12; p.effort = 2; })},
        {"q40", with([](EncodeParams& p) { p.quality = 40; })},
        {"v60", with([](EncodeParams& p) { p.vertices = 60; })},
        {"v60-q70", with([](EncodeParams& p) { p.vertices = 60; p.quality = 70; })},
        {"adaptive", with([](EncodeParams& p) { p.target_bpp = 0.4; p.mesh = MeshMode::Adaptive; })},
        {"geodesic", with([](EncodeParams& p) { p.target_bpp = 0.4; p.mesh = MeshMode::Geodesic; })},
        {"geodesic-q50", with([](EncodeParams& p) { p.quality = 50; p.mesh = MeshMode::Geodesic; })},
        {"geodesic-iso", with([](EncodeParams& p) { p.vertices = 50; p.mesh = MeshMode::Geodesic; p.anisotropy = 0; })},
        {"delaunay", with([](EncodeParams& p) { p.target_bpp = 0.4; p.mesh = MeshMode::Delaunay; })},
        {"edges-off", with([](EncodeParams& p) { p.target_bpp = 0.4; p.edges = false; p.palette = false; })},
        {"lines-off", with([](EncodeParams& p) { p.target_bpp = 0.4; p.lines = false; p.palette = false; })},
        {"snaps-off", with([](EncodeParams& p) { p.target_bpp = 0.4; p.snaps = false; p.palette = false; })},
        {"lattice2", with([](EncodeParams& p) { p.target_bpp = 0.4; p.position_shift = 1; p.palette = false; })},
        {"lattice4-adaptive", with([](EncodeParams& p) { p.vertices = 40; p.position_shift = 2; p.mesh = MeshMode::Adaptive; })},
    };
}

}  // namespace

TEST(EncoderHashes, EveryModeWritesTheRecordedBytes) {
    struct Source {
        const char* file;
        int x, y;
    };
    const Source sources[] = {{"pic5.png", 150, 100}, {"camera.png", 180, 90}, {"aloe_depth.png", 260, 200}};
    std::map<std::string, std::string> got;
    for (const Source& src : sources) {
        Image full;
        ASSERT_TRUE(gtri_test::load_test_image(src.file, full)) << src.file;
        const Image img = gtri_test::crop(full, src.x, src.y, 96, 72);
        for (const Setting& s : settings()) {
            EncodeInput in;
            in.image = &img;
            std::vector<uint8_t> file;
            const Status st = encode(in, s.params, file);
            char hex[17];
            std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a(file)));
            got[std::string(src.file) + " " + s.name] = st ? std::string(hex) + " " + std::to_string(file.size())
                                                           : std::string("error");
        }
    }
    if (std::getenv("GTRI_RECORD_HASHES")) {
        std::ofstream out(GTRI_HASH_FILE);
        out << "# image setting fnv1a-64 bytes (tests/test_encoder_hashes.cpp records them)\n";
        for (const auto& [key, value] : got) out << key << " " << value << "\n";
        GTEST_SKIP() << "recorded " << got.size() << " hashes in " << GTRI_HASH_FILE;
    }
    std::ifstream in(GTRI_HASH_FILE);
    ASSERT_TRUE(in) << "no " << GTRI_HASH_FILE;
    std::map<std::string, std::string> recorded;
    for (std::string line; std::getline(in, line);) {
        if (line.empty() || line[0] == '#') continue;
        std::istringstream ls(line);
        std::string image, setting, rest, word;
        ls >> image >> setting;
        while (ls >> word) rest += (rest.empty() ? "" : " ") + word;
        recorded[image + " " + setting] = rest;
    }
    EXPECT_EQ(recorded.size(), got.size());
    for (const auto& [key, value] : got) EXPECT_EQ(value, recorded[key]) << key;
}
