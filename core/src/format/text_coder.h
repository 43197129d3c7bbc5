// The byte model of the version 10 metadata chunk (docs/FORMAT.md, "M:
// metadata", version 10): oiiotool's command lines, software names and dates are short
// texts a general-purpose compressor cannot learn from themselves, so the
// model is primed with a fixed dictionary of such text before the first
// byte, then carries on adapting. Two predictors:
//  - LZP: the byte that followed the last occurrence of the current
//    3-byte context (in the dictionary and the bytes so far) is guessed,
//    one flag says whether the guess is right; a right guess continues
//    the match at the next byte;
//  - literals, on a miss: 8 binary decisions down a byte tree, each the
//    count-weighted mix of an order-0 and an order-1 estimate.
// Everything is integer arithmetic on state both sides build alike, so the
// decoder reproduces the encoder's probabilities exactly.
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "format/range_coder.h"

namespace gtri {

// The priming dictionary (NUL-terminated; docs/FORMAT.md quotes it).
const char* text_model_dictionary();

class TextModel {
public:
    TextModel();  // primed with the dictionary
    void encode(RangeEncoder& rc, uint8_t byte);
    uint8_t decode(RangeDecoder& rc);

private:
    struct Counts {  // zeros and ones seen at one node of the byte tree
        uint8_t n0 = 0, n1 = 0;
    };
    int guess() const;  // the LZP guess for the next byte, or -1
    uint32_t literal_p0(int node) const;
    void count_literal_bit(int node, int bit);
    void append(uint8_t byte, bool guessed);  // the history, the context table and the match
    template <class Code>
    uint8_t code_byte(Code&& code_bit, int byte);

    std::vector<uint8_t> history_;
    std::vector<int32_t> last_at_;  // context hash -> position after its last occurrence, or -1
    int32_t match_ = -1;            // position whose byte is the next guess, while a guess ran right
    int run_ = 0;                   // right guesses in a row
    std::array<BitModel, 16> hit_;  // by min(run, 15)
    std::array<Counts, 256> order0_;
    std::unique_ptr<std::array<Counts, 256 * 256>> order1_;  // by previous byte and node
};

}  // namespace gtri
