// The plugin through OIIO's C++ API: in-memory IOProxy both ways, and many
// threads reading many files through one ImageCache.
#include <gtest/gtest.h>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagecache.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <thread>

#include "gtri/codec.h"

#ifndef GTRI_PLUGIN_DIR
#error "GTRI_PLUGIN_DIR must name the directory holding gtri.imageio.so"
#endif

using namespace OIIO;

namespace {
void use_plugin() { OIIO::attribute("plugin_searchpath", GTRI_PLUGIN_DIR); }

std::vector<uint8_t> gradient(int w, int h, int nc, int seed) {
    std::vector<uint8_t> px(size_t(w) * h * nc);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < nc; ++c)
                px[(size_t(y) * w + x) * nc + c] =
                    uint8_t((x * (c + 1) + y * 2 + seed * 17 + ((x - w / 2) * (x - w / 2) + (y - h / 3) * (y - h / 3) < 200 ? 90 : 0)) & 0xFF);
    return px;
}

// A reader configuration that reads from `proxy` (which must outlive the input).
ImageSpec proxy_config(Filesystem::IOProxy& proxy) {
    ImageSpec config;
    void* p = &proxy;
    config.attribute("oiio:ioproxy", TypeDesc::PTR, &p);
    return config;
}

std::vector<uint8_t> write_to_memory(const std::vector<uint8_t>& px, int w, int h, int nc,
                                     const std::vector<std::pair<const char*, int>>& options = {}) {
    std::vector<uint8_t> bytes;
    Filesystem::IOVecOutput proxy(bytes);
    auto out = ImageOutput::create("mem.gtri");
    EXPECT_TRUE(out) << OIIO::geterror();
    if (!out) return {};
    EXPECT_TRUE(out->supports("ioproxy"));
    ImageSpec spec(w, h, nc, TypeDesc::UINT8);
    spec.attribute("gtri:bpp", 3.0f);
    for (const auto& [name, value] : options) spec.attribute(name, value);
    void* p = &proxy;
    spec.attribute("oiio:ioproxy", TypeDesc::PTR, &p);
    EXPECT_TRUE(out->open("mem.gtri", spec)) << out->geterror();
    EXPECT_TRUE(out->write_image(TypeDesc::UINT8, px.data())) << out->geterror();
    EXPECT_TRUE(out->close()) << out->geterror();
    return bytes;
}
}  // namespace

TEST(Plugin, InMemoryIOProxyRoundTrip) {
    use_plugin();
    const int w = 70, h = 50, nc = 3;
    auto px = gradient(w, h, nc, 1);
    std::vector<uint8_t> bytes = write_to_memory(px, w, h, nc);
    ASSERT_GT(bytes.size(), 20u);
    EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 4), "GTRI");
    Filesystem::IOMemReader reader(bytes.data(), bytes.size());
    const ImageSpec config = proxy_config(reader);
    auto in = ImageInput::open("mem.gtri", &config);
    ASSERT_TRUE(in) << OIIO::geterror();
    EXPECT_STREQ(in->format_name(), "gtri");
    EXPECT_EQ(in->spec().width, w);
    EXPECT_EQ(in->spec().nchannels, nc);
    std::vector<uint8_t> back(px.size());
    ASSERT_TRUE(in->read_image(0, 0, 0, nc, TypeDesc::UINT8, back.data()));
    double se = 0;
    for (size_t i = 0; i < px.size(); ++i) se += (double(px[i]) - back[i]) * (double(px[i]) - back[i]);
    EXPECT_GT(10 * std::log10(255.0 * 255.0 / (se / px.size() + 1e-12)), 25.0);
}

// The reader's conversion to 8 bits (row-parallel from a megapixel on) gives
// lround(255 v) of the decoder's float pixels, as the encoder rounds when
// it measures a file's PSNR, on one thread and on several.
TEST(Plugin, EightBitPixelsAreTheDecodersRoundedOnAnyThreadCount) {
    use_plugin();
    const int w = 1024, h = 1030, nc = 3;
    std::vector<uint8_t> bytes =
        write_to_memory(gradient(w, h, nc, 2), w, h, nc, {{"gtri:vertices", 300}, {"gtri:effort", 1}});
    ASSERT_GT(bytes.size(), 20u);
    gtri::Image decoded;
    gtri::FileInfo info;
    ASSERT_TRUE(gtri::decode(bytes.data(), bytes.size(), decoded, info));
    std::vector<uint8_t> expected(size_t(w) * h * nc);
    for (int c = 0; c < nc; ++c)
        for (size_t i = 0; i < size_t(w) * h; ++i)
            expected[i * nc + size_t(c)] = uint8_t(std::lround(std::clamp(decoded.plane(c)[i], 0.0f, 1.0f) * 255.0f));
    for (int threads : {1, 0, 3}) {
        Filesystem::IOMemReader reader(bytes.data(), bytes.size());
        const ImageSpec config = proxy_config(reader);
        auto in = ImageInput::open("mem.gtri", &config);
        ASSERT_TRUE(in) << OIIO::geterror();
        in->threads(threads);
        std::vector<uint8_t> back(expected.size());
        ASSERT_TRUE(in->read_image(0, 0, 0, nc, TypeDesc::UINT8, back.data())) << in->geterror();
        EXPECT_TRUE(back == expected) << "threads " << threads;
    }
}

TEST(Plugin, CorruptMemoryFileIsAnErrorNotACrash) {
    use_plugin();
    auto px = gradient(40, 30, 1, 2);
    std::vector<uint8_t> bytes = write_to_memory(px, 40, 30, 1);
    ASSERT_FALSE(bytes.empty());
    for (size_t cut : {size_t(5), bytes.size() / 2, bytes.size() - 2}) {
        Filesystem::IOMemReader reader(bytes.data(), cut);
        const ImageSpec config = proxy_config(reader);
        auto in = ImageInput::create("gtri");
        ASSERT_TRUE(in);
        ImageSpec spec;
        bool opened = in->open("mem.gtri", spec, config);
        if (opened) {
            std::vector<uint8_t> back(40 * 30);
            EXPECT_FALSE(in->read_image(0, 0, 0, 1, TypeDesc::UINT8, back.data()));
        }
        EXPECT_FALSE(in->geterror().empty()) << "cut at " << cut;
    }
}

TEST(Plugin, ManyThreadsThroughOneImageCacheSeeTheSamePixels) {
    use_plugin();
    const int files = 6, w = 48, h = 40;
    std::string dir = Filesystem::temp_directory_path() + "/gtri_cache_test_" + std::to_string(::getpid());
    Filesystem::create_directory(dir);
    std::vector<std::string> names;
    std::vector<std::vector<float>> serial;
    for (int f = 0; f < files; ++f) {
        auto px = gradient(w, h, 3, f);
        std::string name = dir + "/f" + std::to_string(f) + ".gtri";
        auto out = ImageOutput::create(name);
        ASSERT_TRUE(out);
        ImageSpec spec(w, h, 3, TypeDesc::UINT8);
        spec.attribute("gtri:bpp", 2.0f);
        ASSERT_TRUE(out->open(name, spec) && out->write_image(TypeDesc::UINT8, px.data()) && out->close());
        names.push_back(name);
        auto in = ImageInput::open(name);
        ASSERT_TRUE(in);
        std::vector<float> ref(size_t(w) * h * 3);
        ASSERT_TRUE(in->read_image(0, 0, 0, 3, TypeDesc::FLOAT, ref.data()));
        serial.push_back(ref);
    }
    ImageCache* cache = ImageCache::create(false);
    cache->attribute("max_open_files", 3);  // force reopening under load
    std::atomic<int> mismatches{0}, failures{0};
    std::vector<std::thread> threads;
    for (int t = 0; t < 8; ++t)
        threads.emplace_back([&, t] {
            std::vector<float> buf(size_t(w) * h * 3);
            for (int k = 0; k < 30; ++k) {
                int f = (t * 7 + k) % files;
                if (!cache->get_pixels(ustring(names[size_t(f)]), 0, 0, 0, w, 0, h, 0, 1, 0, 3, TypeDesc::FLOAT,
                                       buf.data())) {
                    ++failures;
                    continue;
                }
                if (buf != serial[size_t(f)]) ++mismatches;
            }
        });
    for (auto& th : threads) th.join();
    ImageCache::destroy(cache);
    EXPECT_EQ(failures.load(), 0);
    EXPECT_EQ(mismatches.load(), 0);
    for (const auto& n : names) Filesystem::remove(n);
    Filesystem::remove(dir);
}
