// The encoder's searches on their own (enc/candidate_search.h), below the
// public API: one candidate's samples, trials and searches put together by
// hand, as CandidateEncoder does.
#include <gtest/gtest.h>

#include <cmath>

#include "enc/candidate_search.h"
#include "enc/encode_config.h"
#include "gtri/codec.h"
#include "test_util.h"

using namespace gtri;

namespace {

struct Candidate {
    EncodeInput in;
    CandidateSetup setup;
    FitBuilder samples;
    TrialCoder trials;
    CandidateSearch search;
    Candidate(const Image& img, const EncodeParams& p)
        : in(input_of(img)), setup(in, p, CandidateOptions()), samples(setup), trials(setup, samples),
          search(setup, samples, trials) {}
    static EncodeInput input_of(const Image& img) {
        EncodeInput in;
        in.image = &img;
        return in;
    }
};

double psnr_of(const Trial& t, const Image& img) {
    const double n = double(img.width) * img.height * img.channels;
    return t.sse > 0 ? 10.0 * std::log10(n / t.sse) : 99.0;
}

}  // namespace

// fill_budget: the largest sample count whose file fits the budget at a step;
// one more sample does not fit (or the samples ran out).
TEST(CandidateSearch, FillBudgetFindsTheLargestCountThatFits) {
    const Image img = gtri_test::disc_image(96, 80);
    EncodeParams p;
    p.mesh = MeshMode::Adaptive;
    p.edges = false;
    p.effort = 3;
    Candidate c(img, p);
    c.samples.sample(600);
    for (size_t budget : {size_t(150), size_t(300), size_t(600)}) {
        Trial best;
        ASSERT_TRUE(c.search.fill_budget(budget, 150, best, FitKind::SamplesDelaunay, 50)) << budget;
        EXPECT_LE(best.file.size(), budget);
        EXPECT_GT(best.sse, 0.0);
        if (best.samples < c.samples.max_vertices()) {
            Trial more;
            ASSERT_TRUE(c.trials.run(best.samples + 1, 150, false, more, FitKind::SamplesDelaunay));
            // (The search stops within about 1 % of the budget or a count known not to fit.)
            EXPECT_TRUE(more.file.size() > budget || best.file.size() >= budget * 985 / 1000) << budget;
        }
    }
}

// encode_to_budget: a file within the budget whose PSNR no other step the
// climb tried beats on the same count grid; a budget below the smallest
// file is an error that says so.
TEST(CandidateSearch, RateSearchKeepsTheBudgetAndRefusesTheImpossible) {
    const Image img = gtri_test::disc_image(96, 80);
    EncodeParams p;
    p.mesh = MeshMode::Adaptive;
    p.effort = 1;
    Candidate c(img, p);
    c.samples.sample(400);
    Trial best;
    ASSERT_TRUE(c.search.encode_to_budget(400, best));
    EXPECT_LE(best.file.size(), 400u);
    EXPECT_GT(psnr_of(best, img), 25.0);
    Trial none;
    const Status s = c.search.encode_to_budget(8, none);
    EXPECT_FALSE(s);
    EXPECT_NE(s.message.find("below the smallest file"), std::string::npos) << s.message;
}

// encode_to_quality: the file's PSNR lies in the quality's window.
TEST(CandidateSearch, QualitySearchLandsInTheWindow) {
    const Image img = gtri_test::oblique_edge_image(80, 64, 20.0);
    EncodeParams p;
    p.mesh = MeshMode::Adaptive;
    p.quality = 60;
    Candidate c(img, p);
    c.samples.sample(1024);
    Trial best;
    const double floor = quality_psnr(60), ceiling = quality_psnr(61);
    const auto r = c.search.encode_to_quality(floor, ceiling, best);
    ASSERT_EQ(r, CandidateSearch::QualityResult::Done);  // (1024 samples are plenty for this image)
    EXPECT_GE(psnr_of(best, img), floor);
    EXPECT_LT(psnr_of(best, img), ceiling);
}

// Memory is counted in pixels a group of up to four channels: 1 to 4
// channels as pixels alone, a render's passes as more.
TEST(CandidateSearch, MemoryBoundCountsChannelGroups) {
    EXPECT_FALSE(memory_bound(kLargeImagePixels, 4));
    EXPECT_TRUE(memory_bound(kLargeImagePixels + 1, 1));
    EXPECT_FALSE(memory_bound(512 * 384, 36));   // 1.8 M pixel-groups
    EXPECT_TRUE(memory_bound(1024 * 768, 36));   // 7.1 M
    EXPECT_FALSE(memory_bound(1024 * 768, 20));  // 3.9 M
    EXPECT_TRUE(memory_bound(1024 * 768, 24));   // 4.7 M
}
