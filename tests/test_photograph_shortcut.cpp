// The photograph shortcut (encoder.cpp, docs/ENCODER.md): the flat-block
// statistic that gates it, the reduced image of its trial, and the default
// effort's file on a photograph being effort 1's while a drawing still
// gets the search.
#include <gtest/gtest.h>

#include <vector>

#include "enc/flat_blocks.h"
#include "enc/photograph_trial.h"
#include "gtri/codec.h"
#include "test_util.h"

using namespace gtri;

namespace {

std::vector<uint8_t> encode_ok(const Image& img, EncodeParams p, EncodeStats* st = nullptr) {
    EncodeInput in;
    in.image = &img;
    std::vector<uint8_t> file;
    const Status s = encode(in, p, file, st);
    EXPECT_TRUE(s) << s.message;
    return file;
}

}  // namespace

// Whole 8 x 8 blocks only, every channel: a block with one differing sample
// in any channel is not flat; the partial blocks at the edges are left out.
TEST(FlatBlocks, ShareOfBlocksWithOneValueInEveryChannel) {
    // 20 x 17: 2 x 2 whole blocks, the rest partial.
    Image img = gtri_test::make_image(20, 17, 2, [](int, int, int c) { return c ? 0.25f : 0.5f; });
    EXPECT_DOUBLE_EQ(flat_block_share(img), 1.0);
    img.plane(1)[size_t(3) * 20 + 12] = 0.3f;  // block (1, 0), second channel
    EXPECT_DOUBLE_EQ(flat_block_share(img), 0.75);
    img.plane(0)[size_t(9) * 20 + 0] = 0.1f;  // block (0, 1), first channel
    EXPECT_DOUBLE_EQ(flat_block_share(img), 0.5);
    img.plane(0)[size_t(16) * 20 + 19] = 0.9f;  // a partial block: not counted
    EXPECT_DOUBLE_EQ(flat_block_share(img), 0.5);
    Image small = gtri_test::make_image(7, 30, 1, [](int, int, int) { return 0.0f; });
    EXPECT_EQ(flat_block_share(small), 0.0);  // no whole block
}

// Under a rate, a photograph (no flat block; the layer over four corners
// beats effort 1's mesh by more than 1 dB) gets effort 1's file from the
// effort chosen by size (not by effort 3 asked for by name), and the
// progress it reports still rises to 1. A drawing
// (flat blocks) gets the search, which beats effort 1 there.
TEST(PhotographShortcut, APhotographGetsEffortOnesFileADrawingTheSearch) {
    Image camera, pic5;
    ASSERT_TRUE(gtri_test::load_test_image("camera.png", camera));
    ASSERT_TRUE(gtri_test::load_test_image("pic5.png", pic5));
    const Image photo = gtri_test::crop(camera, 180, 90, 96, 72);
    const Image drawing = gtri_test::crop(pic5, 150, 100, 96, 72);
    ASSERT_LT(flat_block_share(photo), 0.1);
    ASSERT_GT(flat_block_share(drawing), 0.1);
    EncodeParams fast;
    fast.target_bpp = 0.12;
    fast.effort = 1;
    EncodeParams full = fast;
    full.effort = 0;  // chosen by size: 3 here
    std::vector<float> shares;
    full.progress = [&](float s) {
        shares.push_back(s);
        return false;
    };
    EncodeStats st;
    const std::vector<uint8_t> photo_fast = encode_ok(photo, fast);
    EXPECT_EQ(encode_ok(photo, full, &st), photo_fast);
    EXPECT_GT(st.texture_bits, 0u);
    ASSERT_GE(shares.size(), 2u);
    EXPECT_EQ(shares.front(), 0.0f);
    EXPECT_EQ(shares.back(), 1.0f);
    for (size_t i = 1; i < shares.size(); ++i) EXPECT_GT(shares[i], shares[i - 1]);
    // Effort 3 by name is the whole search: on this photograph another file
    // than effort 1's.
    {
        EncodeParams named = fast;
        named.effort = 3;
        EXPECT_NE(encode_ok(photo, named), photo_fast);
    }
    shares.clear();
    EncodeStats fast_st, full_st;
    const std::vector<uint8_t> drawing_fast = encode_ok(drawing, fast, &fast_st);
    const std::vector<uint8_t> drawing_full = encode_ok(drawing, full, &full_st);
    EXPECT_NE(drawing_full, drawing_fast);
    EXPECT_GT(full_st.psnr, fast_st.psnr);
    ASSERT_GE(shares.size(), 2u);
    EXPECT_EQ(shares.back(), 1.0f);
    for (size_t i = 1; i < shares.size(); ++i) EXPECT_GT(shares[i], shares[i - 1]);
}

// The trial's image: the smallest factor of at least 2 that brings it to
// kTrialPixels, each pixel the mean of its block (the border blocks of
// what they hold), the original's types, names and alpha without its
// metadata; an image whose reduction would be under kTrialMinSide is not
// reduced.
TEST(PhotographTrial, ReducesByTheSmallestFactorToBlockMeans) {
    const Image img = gtri_test::make_image(201, 151, 2, [](int x, int y, int c) { return float(x + 1000 * y + 7 * c); });
    EncodeInput in;
    in.image = &img;
    in.pixel_type = PixelType::Half;
    in.channel_types = {PixelType::Half, PixelType::Float};
    in.channel_names = {"Y", "Z"};
    in.alpha_channel = -1;
    in.metadata.push_back(MetaItem{"Software", "", MetaType::String, {}, {}, {"x"}, {}});
    TrialInput t;
    ASSERT_TRUE(reduce_for_trial(in, t));
    EXPECT_EQ(t.factor, 2);
    ASSERT_EQ(t.image.width, 101);
    ASSERT_EQ(t.image.height, 76);
    EXPECT_EQ(t.input.image, &t.image);
    EXPECT_EQ(t.input.channel_types, in.channel_types);
    EXPECT_EQ(t.input.channel_names, in.channel_names);
    EXPECT_TRUE(t.input.metadata.empty());
    auto at = [&](int x, int y, int c) { return t.image.plane(c)[size_t(y) * 101 + size_t(x)]; };
    // (2x + 0.5) + 1000 (2y + 0.5) + 7c: the mean of a whole 2 x 2 block.
    EXPECT_FLOAT_EQ(at(3, 4, 0), 6.5f + 8500.0f);
    EXPECT_FLOAT_EQ(at(3, 4, 1), 6.5f + 8500.0f + 7.0f);
    // The last column holds x = 200 alone, the last row y = 150 alone.
    EXPECT_FLOAT_EQ(at(100, 4, 0), 200.0f + 8500.0f);
    EXPECT_FLOAT_EQ(at(100, 75, 0), 200.0f + 150000.0f);
    EXPECT_FLOAT_EQ(at(0, 75, 1), 0.5f + 150000.0f + 7.0f);
    // A megapixel needs 5 (4 leaves 275 x 250 = 68,750 pixels, above 2^16).
    const Image big = gtri_test::make_image(1100, 1000, 1, [](int, int, int) { return 0.5f; });
    in.image = &big;
    in.channel_types.clear();
    in.channel_names.clear();
    ASSERT_TRUE(reduce_for_trial(in, t));
    EXPECT_EQ(t.factor, 5);
    EXPECT_EQ(t.image.width, 220);
    EXPECT_EQ(t.image.height, 200);
    EXPECT_LE(int64_t(t.image.width) * t.image.height, kTrialPixels);
    // 127 rows reduce to 64 (the last row of one), 126 to 63: too few.
    const Image edge = gtri_test::make_image(300, 127, 1, [](int, int, int) { return 0.5f; });
    in.image = &edge;
    ASSERT_TRUE(reduce_for_trial(in, t));
    EXPECT_EQ(t.image.height, kTrialMinSide);
    const Image small = gtri_test::make_image(300, 126, 1, [](int, int, int) { return 0.5f; });
    in.image = &small;
    EXPECT_FALSE(reduce_for_trial(in, t));
}

// An image large enough for a reduced trial: a photograph's file is the
// layer over four corners, at the default effort and at effort 1 alike
// (effort 1 no longer builds its own mesh first), within the rate; a
// shaded drawing without flat blocks (planes meeting at sharp edges, where
// the mesh wins) is not taken for one.
TEST(PhotographTrial, APhotographGetsTheLayerOverFourCornersAShadedDrawingTheMesh) {
    Image camera;
    ASSERT_TRUE(gtri_test::load_test_image("camera.png", camera));
    const Image& photo = camera;  // 512 x 512: tried at 256 x 256
    ASSERT_LT(flat_block_share(photo), 0.1);
    EncodeParams p;
    p.target_bpp = 0.1;
    EncodeStats st, fast_st;
    const std::vector<uint8_t> file = encode_ok(photo, p, &st);
    EXPECT_EQ(st.vertices, 4u);
    EXPECT_GT(st.texture_bits, 0u);
    EXPECT_LE(file.size(), size_t(0.1 * 512 * 512 / 8));
    EncodeParams fast = p;
    fast.effort = 1;
    EXPECT_EQ(encode_ok(photo, fast, &fast_st), file);
    const Image shaded = gtri_test::make_image(160, 144, 1, [](int x, int y, int) {
        const bool inside = (x - 80) * (x - 80) + (y - 70) * (y - 70) < 50 * 50;
        return inside ? 0.2f + 0.003f * float(x) + 0.001f * float(y) : 0.9f - 0.002f * float(x + y);
    });
    ASSERT_LT(flat_block_share(shaded), 0.1);
    p.target_bpp = 0.15;
    encode_ok(shaded, p, &st);
    EXPECT_GT(st.vertices, 4u);
    EXPECT_EQ(st.texture_bits, 0u);
}
