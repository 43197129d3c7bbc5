// The plugin through OIIO's C++ API: in-memory IOProxy both ways, and many
// threads reading many files through one ImageCache.
#include <gtest/gtest.h>

#include <Imath/half.h>
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagecache.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <thread>
#include <tuple>
#include <unistd.h>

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
                                     const std::vector<std::pair<const char*, int>>& options = {},
                                     const std::vector<std::pair<const char*, float>>& float_options = {}) {
    std::vector<uint8_t> bytes;
    Filesystem::IOVecOutput proxy(bytes);
    auto out = ImageOutput::create("mem.gtri");
    EXPECT_TRUE(out) << OIIO::geterror();
    if (!out) return {};
    EXPECT_TRUE(out->supports("ioproxy"));
    ImageSpec spec(w, h, nc, TypeDesc::UINT8);
    spec.attribute("gtri:bpp", 3.0f);
    for (const auto& [name, value] : options) spec.attribute(name, value);
    for (const auto& [name, value] : float_options) spec.attribute(name, value);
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

// The image is encoded when its last pixels arrive: the write call that
// completes it reports a failed encode (the one ImageBuf::write sees), and
// close() after it says the file was not written.
TEST(Plugin, TheCallThatCompletesTheImageReportsAFailedEncode) {
    use_plugin();
    const int w = 64, h = 48;
    auto px = gradient(w, h, 1, 3);
    std::vector<uint8_t> bytes;
    Filesystem::IOVecOutput proxy(bytes);
    auto out = ImageOutput::create("mem.gtri");
    ASSERT_TRUE(out);
    ImageSpec spec(w, h, 1, TypeDesc::UINT8);
    spec.attribute("gtri:bpp", 0.001f);  // far below the smallest file
    void* p = &proxy;
    spec.attribute("oiio:ioproxy", TypeDesc::PTR, &p);
    ASSERT_TRUE(out->open("mem.gtri", spec)) << out->geterror();
    for (int y = 0; y < h - 1; ++y) EXPECT_TRUE(out->write_scanline(y, 0, TypeDesc::UINT8, &px[size_t(y) * w]));
    EXPECT_FALSE(out->write_scanline(h - 1, 0, TypeDesc::UINT8, &px[size_t(h - 1) * w]));
    EXPECT_NE(out->geterror().find("rate"), std::string::npos);
    EXPECT_FALSE(out->close());
    EXPECT_TRUE(bytes.empty());
}

// Tiles of an image whose data window starts off the origin (negative y)
// arrive in any order; the file keeps both windows and the pixels.
TEST(Plugin, TilesWithAnOffsetOriginRoundTrip) {
    use_plugin();
    const int w = 50, h = 40, tile = 16;
    auto px = gradient(w, h, 1, 4);
    std::vector<uint8_t> bytes;
    Filesystem::IOVecOutput proxy(bytes);
    auto out = ImageOutput::create("mem.gtri");
    ASSERT_TRUE(out);
    ASSERT_TRUE(out->supports("tiles") && out->supports("negativeorigin") && out->supports("displaywindow"));
    ImageSpec spec(w, h, 1, TypeDesc::UINT8);
    spec.x = 3;
    spec.y = -7;
    spec.full_x = 0;
    spec.full_y = -10;
    spec.full_width = 60;
    spec.full_height = 55;
    spec.tile_width = spec.tile_height = tile;
    spec.attribute("gtri:bpp", 4.0f);
    void* p = &proxy;
    spec.attribute("oiio:ioproxy", TypeDesc::PTR, &p);
    ASSERT_TRUE(out->open("mem.gtri", spec)) << out->geterror();
    std::vector<uint8_t> tile_px(size_t(tile) * tile);
    for (int ty = (h - 1) / tile * tile; ty >= 0; ty -= tile)  // last row of tiles first
        for (int tx = 0; tx < w; tx += tile) {
            std::fill(tile_px.begin(), tile_px.end(), uint8_t(0));
            for (int y = ty; y < std::min(h, ty + tile); ++y)
                for (int x = tx; x < std::min(w, tx + tile); ++x)
                    tile_px[size_t(y - ty) * tile + size_t(x - tx)] = px[size_t(y) * w + size_t(x)];
            EXPECT_TRUE(out->write_tile(spec.x + tx, spec.y + ty, 0, TypeDesc::UINT8, tile_px.data()))
                << out->geterror();
        }
    ASSERT_TRUE(out->close()) << out->geterror();
    ASSERT_FALSE(bytes.empty());
    Filesystem::IOMemReader reader(bytes.data(), bytes.size());
    const ImageSpec config = proxy_config(reader);
    auto in = ImageInput::open("mem.gtri", &config);
    ASSERT_TRUE(in) << OIIO::geterror();
    const ImageSpec& s = in->spec();
    EXPECT_EQ(s.x, 3);
    EXPECT_EQ(s.y, -7);
    EXPECT_EQ(s.width, w);
    EXPECT_EQ(s.full_x, 0);
    EXPECT_EQ(s.full_y, -10);
    EXPECT_EQ(s.full_width, 60);
    EXPECT_EQ(s.full_height, 55);
    EXPECT_EQ(s.find_attribute("gtri:data_origin"), nullptr);
    std::vector<uint8_t> back(px.size());
    ASSERT_TRUE(in->read_image(0, 0, 0, 1, TypeDesc::UINT8, back.data())) << in->geterror();
    double se = 0;
    for (size_t i = 0; i < px.size(); ++i) se += (double(px[i]) - back[i]) * (double(px[i]) - back[i]);
    EXPECT_GT(10 * std::log10(255.0 * 255.0 / (se / px.size() + 1e-12)), 30.0);
}

// Closed before every pixel arrived: no file, and close() says so.
TEST(Plugin, ClosingAnIncompleteImageWritesNothing) {
    use_plugin();
    const std::string name =
        Filesystem::temp_directory_path() + "/gtri_incomplete_" + std::to_string(::getpid()) + ".gtri";
    auto out = ImageOutput::create(name);
    ASSERT_TRUE(out);
    ImageSpec spec(20, 10, 1, TypeDesc::UINT8);
    ASSERT_TRUE(out->open(name, spec));
    std::vector<uint8_t> row(20, 7);
    for (int y = 0; y < 9; ++y) ASSERT_TRUE(out->write_scanline(y, 0, TypeDesc::UINT8, row.data()));
    EXPECT_FALSE(out->close());
    EXPECT_NE(out->geterror().find("1 of 10 scanlines missing"), std::string::npos);
    EXPECT_FALSE(Filesystem::exists(name));
}

// Options are checked at open(), before any pixel is sent.
TEST(Plugin, WrongOptionsAreRefusedAtOpen) {
    use_plugin();
    auto out = ImageOutput::create("x.gtri");
    ASSERT_TRUE(out);
    ImageSpec spec(20, 10, 1, TypeDesc::UINT8);
    spec.attribute("gtri:vertices", 201);  // more than the 20 x 10 pixels
    EXPECT_FALSE(out->open("x.gtri", spec));
    EXPECT_NE(out->geterror().find("gtri:vertices must be a whole number from 4 to 200"), std::string::npos);
}

// write_image's progress callback hears the encode, with shares that never
// fall and end at 1; a callback that asks to stop makes the write fail and
// leaves no file.
TEST(Plugin, WriteImageReportsProgressAndCanBeStopped) {
    use_plugin();
    const int w = 96, h = 80;
    auto px = gradient(w, h, 1, 5);
    struct Log {
        std::vector<float> shares;
        size_t stop_after = 0;  // 0: never
    };
    auto callback = [](void* opaque, float done) {
        Log* log = static_cast<Log*>(opaque);
        log->shares.push_back(done);
        return log->stop_after > 0 && log->shares.size() >= log->stop_after;
    };
    const std::string name = Filesystem::temp_directory_path() + "/gtri_progress_" + std::to_string(::getpid()) + ".gtri";
    for (size_t stop_after : {size_t(0), size_t(2)}) {
        Log log;
        log.stop_after = stop_after;
        auto out = ImageOutput::create(name);
        ASSERT_TRUE(out);
        ImageSpec spec(w, h, 1, TypeDesc::UINT8);
        spec.attribute("gtri:bpp", 0.5f);
        spec.attribute("gtri:effort", 3);
        // (No palette: its exact file fits the rate and would end the encode
        // before the search reports anything between 0 and 1.)
        spec.attribute("gtri:palette", "off");
        ASSERT_TRUE(out->open(name, spec)) << out->geterror();
        const bool wrote = out->write_image(TypeDesc::UINT8, px.data(), AutoStride, AutoStride, AutoStride, callback, &log);
        const bool closed = out->close();
        if (stop_after == 0) {
            EXPECT_TRUE(wrote && closed) << out->geterror();
            ASSERT_GE(log.shares.size(), 3u);
            EXPECT_EQ(log.shares.front(), 0.0f);
            EXPECT_EQ(log.shares.back(), 1.0f);
            for (size_t i = 1; i < log.shares.size(); ++i) EXPECT_GT(log.shares[i], log.shares[i - 1]);
            EXPECT_TRUE(Filesystem::exists(name));
            Filesystem::remove(name);
        } else {
            EXPECT_FALSE(wrote);
            EXPECT_NE(out->geterror().find("stopped"), std::string::npos);
            EXPECT_EQ(log.shares.size(), stop_after);  // no report after the stop
            EXPECT_FALSE(Filesystem::exists(name));
        }
    }
}

namespace {
// Opens in-memory file `bytes` with reader hints; null (and the error in
// `error`) if open() refuses.
std::unique_ptr<ImageInput> open_with_hints(Filesystem::IOMemReader& reader,
                                            const std::vector<std::pair<const char*, std::string>>& hints,
                                            std::string* error = nullptr) {
    ImageSpec config = proxy_config(reader);
    for (const auto& [name, value] : hints) config.attribute(name, value);
    auto in = ImageInput::create("gtri");
    EXPECT_TRUE(in) << OIIO::geterror();
    if (!in) return nullptr;
    ImageSpec spec;
    if (!in->open("mem.gtri", spec, config)) {
        if (error) *error = in->geterror();
        return nullptr;
    }
    return in;
}
}  // namespace

// Reader hints out of range, malformed, unknown or clashing are refused at
// open() with a message that names them; the read size is capped.
TEST(Plugin, WrongReaderHintsAreRefusedAtOpen) {
    use_plugin();
    const int w = 40, h = 30;
    const std::vector<uint8_t> bytes = write_to_memory(gradient(w, h, 1, 3), w, h, 1, {{"gtri:effort", 1}});
    const std::vector<std::pair<std::vector<std::pair<const char*, std::string>>, const char*>> cases = {
        {{{"gtri:scale", "0"}}, "gtri:scale must be a number from 1/16"},
        {{{"gtri:scale", "-2"}}, "gtri:scale must be a number from 1/16"},
        {{{"gtri:scale", "abc"}}, "gtri:scale must be a number from 1/16"},
        {{{"gtri:scale", "17"}}, "gtri:scale must be a number from 1/16"},
        {{{"gtri:scale", "nan"}}, "gtri:scale must be a number from 1/16"},
        {{{"gtri:resolution", "0x5"}}, "gtri:resolution must be a size"},
        {{{"gtri:resolution", "axb"}}, "gtri:resolution must be a size"},
        {{{"gtri:resolution", "12.5x4"}}, "gtri:resolution must be a size"},
        {{{"gtri:resolution", "70000x10"}}, "larger than gtri reads"},
        {{{"gtri:resolution", "20000x20000"}}, "larger than gtri reads"},
        {{{"gtri:scale", "2"}, {"gtri:resolution", "80x60"}}, "not both"},
        {{{"gtri:mipmap", "maybe"}}, "gtri:mipmap must be"},
        {{{"gtri:scael", "2"}}, "unknown reader hint gtri:scael"},
    };
    for (const auto& [hints, message] : cases) {
        Filesystem::IOMemReader reader(bytes.data(), bytes.size());
        std::string error;
        EXPECT_FALSE(open_with_hints(reader, hints, &error)) << hints[0].first << " " << hints[0].second;
        EXPECT_NE(error.find(message), std::string::npos) << error;
    }
    // The largest scale of an image this size is within the cap.
    Filesystem::IOMemReader reader(bytes.data(), bytes.size());
    auto in = open_with_hints(reader, {{"gtri:scale", "16"}});
    ASSERT_TRUE(in);
    EXPECT_EQ(in->spec().width, 16 * w);
}

// A scaled read reports its size, and its resolution (pixels per inch)
// scaled with it; the file's own attributes stay.
TEST(Plugin, ScaledReadsReportTheirSizeAndResolution) {
    use_plugin();
    const int w = 40, h = 30;
    const std::vector<uint8_t> bytes =
        write_to_memory(gradient(w, h, 3, 4), w, h, 3, {{"gtri:effort", 1}}, {{"XResolution", 72.0f}, {"YResolution", 72.0f}});
    for (const auto& [name, value, ow, oh] : std::vector<std::tuple<const char*, std::string, int, int>>{
             {"gtri:scale", "2.5", 100, 75}, {"gtri:scale", "0.25", 10, 8}, {"gtri:resolution", "80x15", 80, 15}}) {
        Filesystem::IOMemReader reader(bytes.data(), bytes.size());
        auto in = open_with_hints(reader, {{name, value}});
        ASSERT_TRUE(in) << name << " " << value;
        const ImageSpec& spec = in->spec();
        EXPECT_EQ(spec.width, ow);
        EXPECT_EQ(spec.height, oh);
        EXPECT_EQ(spec.full_width, ow);
        EXPECT_EQ(spec.nchannels, 3);
        EXPECT_NEAR(spec.get_float_attribute("XResolution"), 72.0 * ow / w, 1e-3);
        EXPECT_NEAR(spec.get_float_attribute("YResolution"), 72.0 * oh / h, 1e-3);
        EXPECT_EQ(spec.get_string_attribute("compression"), "gtri");
        std::vector<uint8_t> px(size_t(ow) * oh * 3);
        EXPECT_TRUE(in->read_image(0, 0, 0, 3, TypeDesc::UINT8, px.data())) << in->geterror();
    }
}

// The MIP chain, with gtri:mipmap 1 (or GTRI_MIPMAP=1): floor(log2(max(w,
// h))) + 1 levels of ceil(w / 2^k) x ceil(h / 2^k), none without; levels
// read in any order, from several threads at once, give the pixels each
// gives alone.
TEST(Plugin, MipLevelsReadInAnyOrderFromThreadsAgree) {
    use_plugin();
    const int w = 76, h = 40, nc = 3;
    const std::vector<uint8_t> bytes = write_to_memory(gradient(w, h, nc, 6), w, h, nc, {{"gtri:effort", 1}});
    const std::vector<std::pair<int, int>> sizes = {{76, 40}, {38, 20}, {19, 10}, {10, 5}, {5, 3}, {3, 2}, {2, 1}};
    std::vector<std::vector<uint8_t>> alone;
    for (size_t k = 0; k < sizes.size(); ++k) {
        Filesystem::IOMemReader reader(bytes.data(), bytes.size());
        auto in = open_with_hints(reader, {{"gtri:mipmap", "1"}});
        ASSERT_TRUE(in);
        ASSERT_TRUE(in->seek_subimage(0, int(k))) << k;
        EXPECT_EQ(in->current_miplevel(), int(k));
        EXPECT_EQ(in->spec().width, sizes[k].first);
        EXPECT_EQ(in->spec().height, sizes[k].second);
        alone.emplace_back(size_t(sizes[k].first) * sizes[k].second * nc);
        ASSERT_TRUE(in->read_image(0, int(k), 0, nc, TypeDesc::UINT8, alone.back().data())) << in->geterror();
        if (k + 1 == sizes.size()) {
            EXPECT_FALSE(in->seek_subimage(0, int(k) + 1));
        }
    }
    // Level 1 is level 0 box-filtered (to within 8-bit rounding of each).
    for (int j = 0; j < 20; ++j)
        for (int i = 0; i < 38; ++i) {
            double sum = 0;
            for (int dy = 0; dy < 2; ++dy)
                for (int dx = 0; dx < 2; ++dx) sum += alone[0][((size_t(2 * j + dy) * w) + 2 * i + dx) * nc];
            EXPECT_NEAR(alone[1][(size_t(j) * 38 + i) * nc], sum / 4, 1.01) << i << "," << j;
        }
    Filesystem::IOMemReader reader(bytes.data(), bytes.size());
    auto in = open_with_hints(reader, {{"gtri:mipmap", "1"}});
    ASSERT_TRUE(in);
    std::vector<std::thread> threads;
    std::vector<int> failures(4, 0);
    for (int t = 0; t < 4; ++t)
        threads.emplace_back([&, t] {
            std::vector<size_t> order(sizes.size());
            for (size_t k = 0; k < order.size(); ++k) order[k] = (k * 3 + size_t(t) * 5) % order.size();
            for (size_t k : order) {
                std::vector<uint8_t> px(alone[k].size());
                if (!in->read_image(0, int(k), 0, nc, TypeDesc::UINT8, px.data()) || px != alone[k]) ++failures[size_t(t)];
            }
        });
    for (auto& t : threads) t.join();
    EXPECT_EQ(failures, std::vector<int>(4, 0));
    for (const char* off : {"0", ""}) {  // off, and the default (no hint, no GTRI_MIPMAP)
        Filesystem::IOMemReader reader1(bytes.data(), bytes.size());
        auto one = *off ? open_with_hints(reader1, {{"gtri:mipmap", off}}) : open_with_hints(reader1, {});
        ASSERT_TRUE(one);
        EXPECT_FALSE(one->seek_subimage(0, 1)) << "gtri:mipmap \"" << off << "\"";
    }
    // The environment turns the chain on for tools that pass no hints.
    setenv("GTRI_MIPMAP", "1", 1);
    Filesystem::IOMemReader reader2(bytes.data(), bytes.size());
    auto env = open_with_hints(reader2, {});
    unsetenv("GTRI_MIPMAP");
    ASSERT_TRUE(env);
    EXPECT_TRUE(env->seek_subimage(0, 6));
}

// A render's passes in one file (format version 11): 36 channels of half
// data share one mesh; their names come back in order, alpha and depth are
// known by name though alpha is not the last channel, and the values are
// those written within the rate's error.
TEST(Plugin, ThirtySixChannelsKeepTheirNamesAndValues) {
    use_plugin();
    const int w = 64, h = 48, nc = 36;
    std::vector<std::string> names = {"R", "G", "B", "A", "Z", "N.x", "N.y", "N.z", "id"};
    while (int(names.size()) < nc) names.push_back("matte" + std::to_string(names.size()));
    std::vector<float> px(size_t(w) * h * nc);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const bool inside = (x - 30) * (x - 30) + (y - 22) * (y - 22) < 15 * 15;
            for (int c = 0; c < nc; ++c)
                px[(size_t(y) * w + x) * nc + c] =
                    c == 4 ? (inside ? 5.0f + 0.01f * x : 20.0f) : inside ? 0.1f + 0.02f * c : 0.01f * c * x / w;
        }
    std::vector<uint8_t> bytes;
    {
        Filesystem::IOVecOutput proxy(bytes);
        auto out = ImageOutput::create("mem.gtri");
        ASSERT_TRUE(out);
        ImageSpec spec(w, h, nc, TypeDesc::HALF);
        spec.channelnames = names;
        spec.alpha_channel = 3;
        spec.z_channel = 4;
        spec.attribute("compression", "gtri:90");
        void* p = &proxy;
        spec.attribute("oiio:ioproxy", TypeDesc::PTR, &p);
        ASSERT_TRUE(out->open("mem.gtri", spec)) << out->geterror();
        ASSERT_TRUE(out->write_image(TypeDesc::FLOAT, px.data())) << out->geterror();
        ASSERT_TRUE(out->close()) << out->geterror();
    }
    // The version written: from 11 on, more than four channels; 17, its
    // half colour through the PQ transfer.
    ASSERT_EQ(bytes[4], 17);
    Filesystem::IOMemReader reader(bytes.data(), bytes.size());
    const ImageSpec config = proxy_config(reader);
    auto in = ImageInput::open("mem.gtri", &config);
    ASSERT_TRUE(in) << OIIO::geterror();
    const ImageSpec& spec = in->spec();
    EXPECT_EQ(spec.nchannels, nc);
    EXPECT_EQ(spec.channelnames, names);
    EXPECT_EQ(spec.format, TypeDesc::HALF);
    EXPECT_EQ(spec.alpha_channel, 3);
    EXPECT_EQ(spec.z_channel, 4);
    std::vector<float> back(px.size());
    ASSERT_TRUE(in->read_image(0, 0, 0, nc, TypeDesc::FLOAT, back.data()));
    for (int c = 0; c < nc; ++c) {
        double se = 0, peak = 0;
        for (size_t i = size_t(c); i < px.size(); i += nc) {
            se += (double(px[i]) - back[i]) * (double(px[i]) - back[i]);
            peak = std::max(peak, std::fabs(double(px[i])));
        }
        const double rms = std::sqrt(se / (double(w) * h));
        EXPECT_LT(rms, 0.02 * std::max(peak, 1.0)) << names[size_t(c)];
    }
    // More than 64 channels is refused at open, naming the limit.
    auto out = ImageOutput::create("many.gtri");
    ImageSpec wide(8, 8, 65, TypeDesc::HALF);
    EXPECT_FALSE(out->open(Filesystem::temp_directory_path() + "/gtri_65.gtri", wide));
    EXPECT_NE(out->geterror().find("1 to 64 channels"), std::string::npos);
}

// Per-channel formats (a render's half colour beside float depth and an
// 8-bit matte): written by scanlines or tiles, from float or native data,
// they come back as the same list, and a native read gives each channel's
// samples in its own type.
TEST(Plugin, PerChannelFormatsSurviveScanlinesAndTiles) {
    use_plugin();
    const int w = 40, h = 30, nc = 5;
    const std::vector<TypeDesc> formats = {TypeDesc::HALF, TypeDesc::HALF, TypeDesc::HALF, TypeDesc::FLOAT,
                                           TypeDesc::UINT8};
    std::vector<float> px(size_t(w) * h * nc);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const bool inside = (x - 18) * (x - 18) + (y - 14) * (y - 14) < 9 * 9;
            float* p = &px[(size_t(y) * w + x) * nc];
            p[0] = inside ? 3.0f : 0.05f;
            p[1] = 0.2f + 0.01f * x;
            p[2] = 0.4f;
            p[3] = inside ? 1000.0f + x : 5000.0f;  // depth beyond half's precision
            p[4] = inside ? 1.0f : 0.0f;
        }
    for (bool tiled : {false, true}) {
        std::vector<uint8_t> bytes;
        {
            Filesystem::IOVecOutput proxy(bytes);
            auto out = ImageOutput::create("mem.gtri");
            ASSERT_TRUE(out);
            ASSERT_TRUE(out->supports("channelformats"));
            ImageSpec spec(w, h, nc, TypeDesc::FLOAT);
            spec.channelformats = formats;
            spec.channelnames = {"R", "G", "B", "Z", "matte"};
            if (tiled) spec.tile_width = spec.tile_height = 16;  // (edge tiles overhang)
            spec.attribute("compression", "gtri:95");
            void* p = &proxy;
            spec.attribute("oiio:ioproxy", TypeDesc::PTR, &p);
            ASSERT_TRUE(out->open("mem.gtri", spec)) << out->geterror();
            ASSERT_TRUE(out->write_image(TypeDesc::FLOAT, px.data())) << out->geterror();
            ASSERT_TRUE(out->close()) << out->geterror();
        }
        ASSERT_EQ(bytes[4], 17);  // (its half colour through the PQ transfer)
        Filesystem::IOMemReader reader(bytes.data(), bytes.size());
        const ImageSpec config = proxy_config(reader);
        auto in = ImageInput::open("mem.gtri", &config);
        ASSERT_TRUE(in) << OIIO::geterror();
        const ImageSpec& spec = in->spec();
        EXPECT_EQ(spec.format, TypeDesc::FLOAT) << "the widest";
        EXPECT_EQ(spec.channelformats, formats);
        EXPECT_EQ(spec.pixel_bytes(true), size_t(3 * 2 + 4 + 1));
        std::vector<float> back(px.size());
        ASSERT_TRUE(in->read_image(0, 0, 0, nc, TypeDesc::FLOAT, back.data()));
        std::vector<uint8_t> native(spec.image_bytes(true));
        ASSERT_TRUE(in->read_image(0, 0, 0, nc, TypeDesc::UNKNOWN, native.data()));
        double z_rel = 0;
        for (size_t i = 0; i < size_t(w) * h; ++i) {
            const uint8_t* n = native.data() + i * spec.pixel_bytes(true);
            Imath::half r;
            std::memcpy(&r, n, 2);
            float z;
            std::memcpy(&z, n + 6, 4);
            EXPECT_EQ(float(r), back[i * nc]) << "R as half, pixel " << i;
            EXPECT_EQ(z, back[i * nc + 3]) << "Z as float, pixel " << i;
            EXPECT_NEAR(float(n[10]) / 255.0f, back[i * nc + 4], 1e-6f) << "matte as 8 bits, pixel " << i;
            z_rel = std::max(z_rel, std::fabs(double(z) / px[i * nc + 3] - 1.0));
        }
        EXPECT_LT(z_rel, 0.05) << (tiled ? "tiled" : "scanlines");
    }
}
