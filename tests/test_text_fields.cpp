// io/TextFields: whole-field number parses, the fields data files are written with, and the
// UTF-8 check a recorded path passes.

#include "io/TextFields.hpp"

#include <gtest/gtest.h>
#include <rapidcheck.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

namespace granshear {
namespace {

std::string printed(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

TEST(TextFields, AFieldIsWhatPrintfWritesWithSeventeenDigits) {
    // Data files and dumps hold "%.17g": the files written before appendField must come out
    // byte for byte the same, over every finite double.
    const double edges[] = {0.0,
                            -0.0,
                            1.0,
                            -1.0,
                            0.1,
                            1e-5,
                            1e16,
                            1e17,
                            123456789012345678.0,
                            0.85,
                            1.0 / 3.0,
                            std::numeric_limits<double>::denorm_min(),
                            std::numeric_limits<double>::min(),
                            std::numeric_limits<double>::max(),
                            -std::numeric_limits<double>::max(),
                            9.999999999999999e22};
    for (double v : edges) {
        std::string out;
        appendField(out, v);
        EXPECT_EQ(out, printed(v));
    }
    EXPECT_TRUE(rc::check([] {
        const auto bits = *rc::gen::arbitrary<std::uint64_t>();
        double v;
        std::memcpy(&v, &bits, sizeof v); // every exponent and sign
        if (!std::isfinite(v)) v = 0.5;
        const double scaled = (*rc::gen::inRange(-100000000, 100000000)) / 997.0;
        for (double w : {v, scaled}) {
            std::string out;
            appendField(out, w);
            RC_ASSERT(out == printed(w));
        }
    }));
    std::string line;
    appendLine(line, std::int64_t{-42}, 7, 0.5, 0);
    EXPECT_EQ(line, "-42 7 0.5 0\n");
}

TEST(TextFields, IsUtf8AcceptsWellFormedTextOnly) {
    EXPECT_TRUE(isUtf8(""));
    EXPECT_TRUE(isUtf8("/tmp/packing.data"));
    EXPECT_TRUE(isUtf8("/tmp/σ-φ 0.85/ß.data"));    // two-byte sequences
    EXPECT_TRUE(isUtf8("/tmp/\xe2\x82\xac.data"));  // € (three bytes)
    EXPECT_TRUE(isUtf8("\xf0\x9f\x98\x80"));        // U+1F600 (four bytes)
    EXPECT_TRUE(isUtf8("\xf4\x8f\xbf\xbf"));        // U+10FFFF, the last code point
    EXPECT_TRUE(isUtf8(std::string("a\nb\0c", 5))); // control bytes are text
    EXPECT_FALSE(isUtf8("\xff\xfe.data"));          // no lead byte
    EXPECT_FALSE(isUtf8("\x80"));                   // a lone continuation byte
    EXPECT_FALSE(isUtf8("\xc3"));                   // cut short
    EXPECT_FALSE(isUtf8("\xe2\x82"));               // cut short
    EXPECT_FALSE(isUtf8("\xc3\x28"));               // continuation byte missing
    EXPECT_FALSE(isUtf8("\xc0\xaf"));               // overlong '/'
    EXPECT_FALSE(isUtf8("\xe0\x80\xaf"));           // overlong '/'
    EXPECT_FALSE(isUtf8("\xed\xa0\x80"));           // a UTF-16 surrogate
    EXPECT_FALSE(isUtf8("\xf4\x90\x80\x80"));       // beyond U+10FFFF
    EXPECT_FALSE(isUtf8("\xf8\x88\x80\x80\x80"));   // five-byte form
}

TEST(TextFields, NumbersParseWholeOrAreRefusedNamingTheField) {
    const std::string path = "f.data";
    const FieldSource at{path, 7};
    EXPECT_EQ(parseReal("1.5e-3", at, "x"), 1.5e-3);
    EXPECT_EQ(parseInteger("-42", at, "id"), -42);
    for (const char* bad : {"1,5", "9.35abc", "inf", "nan", "", "+-1.5", "+"})
        EXPECT_THROW(parseReal(bad, at, "x"), std::invalid_argument) << bad;
    EXPECT_EQ(parseReal("+1.5", at, "x"), 1.5);
    // The hostile-input pass: "+-3" was read as -3 (from_chars after the '+').
    for (const char* bad : {"+-3", "9223372036854775808", "-9223372036854775809", "0x10", " 5"})
        EXPECT_THROW(parseInteger(bad, at, "id"), std::invalid_argument) << bad;
    EXPECT_EQ(parseInteger("+3", at, "id"), 3);
    try {
        parseInteger("92.5", at, "id");
        ADD_FAILURE() << "92.5 read as an integer";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("f.data:7"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("id"), std::string::npos) << e.what();
    }
}

} // namespace
} // namespace granshear
