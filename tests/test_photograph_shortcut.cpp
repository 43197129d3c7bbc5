// The photograph shortcut (encoder.cpp, docs/ENCODER.md): the flat-block
// statistic that gates it, and the default effort's file on a photograph
// being effort 1's while a drawing still gets the search.
#include <gtest/gtest.h>

#include <vector>

#include "enc/flat_blocks.h"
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
