// The speech module's rules on small cases worked out by hand (docs/lipsync.md).
#include <gtest/gtest.h>

#include "iface/speech/dynlib.h"
#include "iface/speech/speech.h"

namespace iface::speech {
namespace {

Transcription phones(std::vector<Phone> p) {
  Transcription t;
  t.phones = std::move(p);
  t.duration = t.phones.back().end;
  return t;
}

TEST(MouthSegments, VeryShortPhonemesMergeIntoANeighbour) {
  // T lasts 30 ms (< 50 ms): it goes to the longer neighbour (0.3 s before, 0.27 s after), and
  // the two A/I segments become one.
  auto s = mouthSegments(phones({{"SIL", 0, 0.2}, {"AA", 0.2, 0.5}, {"T", 0.5, 0.53}, {"AA", 0.53, 0.8}}), {});
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].position, Position::kRest);
  EXPECT_EQ(s[1].position, Position::kAI);
  EXPECT_DOUBLE_EQ(s[1].start, 0.2);
  EXPECT_DOUBLE_EQ(s[1].end, 0.8);
}

TEST(MouthSegments, BilabialsAreKeptAndLengthenedToAFrame) {
  // B lasts 20 ms: never merged; lengthened to 1/30 s + 2 ms, half from each side.
  auto s = mouthSegments(phones({{"SIL", 0, 0.3}, {"AA", 0.3, 0.5}, {"B", 0.5, 0.52}, {"AA", 0.52, 0.8}}), {});
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(s[2].position, Position::kMBP);
  double missing = (1.0 / 30 + 0.002) - 0.02;
  EXPECT_NEAR(s[2].start, 0.5 - missing / 2, 1e-12);
  EXPECT_NEAR(s[2].end, 0.52 + missing / 2, 1e-12);
  EXPECT_DOUBLE_EQ(s[1].end, s[2].start);
  EXPECT_DOUBLE_EQ(s[3].start, s[2].end);
}

TEST(MouthSegments, ClosureReachesBackIntoAPause) {
  // After 0.4 s of rest, M closes 0.1 s early (at most half the pause).
  auto s = mouthSegments(phones({{"SIL", 0, 0.4}, {"M", 0.4, 0.5}, {"AA", 0.5, 0.8}}), {});
  ASSERT_EQ(s.size(), 3u);
  EXPECT_NEAR(s[1].start, 0.3, 1e-12);
  EXPECT_NEAR(s[0].end, 0.3, 1e-12);
  CoarticulationOptions none;
  none.pre_closure = 0;
  EXPECT_NEAR(mouthSegments(phones({{"SIL", 0, 0.4}, {"M", 0.4, 0.5}, {"AA", 0.5, 0.8}}), none)[1].start, 0.4, 1e-12);
}

TEST(MouthSegments, DiphthongsSplit) {
  // AY: A/I for the first 60 %, then E.
  auto s = mouthSegments(phones({{"SIL", 0, 0.1}, {"AY", 0.1, 0.35}, {"SIL", 0.35, 0.5}}), {});
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(s[1].position, Position::kAI);
  EXPECT_EQ(s[2].position, Position::kE);
  EXPECT_NEAR(s[1].end, 0.25, 1e-12);
}

TEST(MouthEntries, CrossFadesAndBilabialClosureByHand) {
  // rest [0, 0.2], A/I [0.2, 0.5], MBP [0.5, 0.55], A/I [0.55, 0.8], rest [0.8, 1].
  // Fades of 70 ms: centred at 0.2 and 0.8; before the bilabial wholly in the A/I before it
  // [0.43, 0.5], after it wholly in the A/I after it [0.55, 0.62].
  std::vector<MouthSegment> s = {{Position::kRest, 0, 0.2}, {Position::kAI, 0.2, 0.5}, {Position::kMBP, 0.5, 0.55},
                                 {Position::kAI, 0.55, 0.8}, {Position::kRest, 0.8, 1.0}};
  auto e = mouthEntries(s, {});
  ASSERT_EQ(e.size(), 3u);
  EXPECT_NEAR(e[0].start, 0.165, 1e-9);
  EXPECT_NEAR(e[0].fade_in, 0.07, 1e-9);
  EXPECT_NEAR(e[0].hold, 0.43 - 0.235, 1e-9);
  EXPECT_NEAR(e[0].fade_out, 0.07, 1e-9);
  EXPECT_EQ(e[1].position, Position::kMBP);
  EXPECT_NEAR(e[1].start, 0.43, 1e-9);
  EXPECT_NEAR(e[1].fade_in, 0.07, 1e-9);
  EXPECT_NEAR(e[1].hold, 0.05, 1e-9);  // the whole bilabial, closed
  EXPECT_NEAR(e[1].fade_out, 0.07, 1e-9);
  EXPECT_NEAR(e[2].start, 0.55, 1e-9);
  EXPECT_NEAR(e[2].hold, 0.765 - 0.62, 1e-9);
}

TEST(MouthEntries, RoundingIsAnticipated) {
  // E [0, 0.3], etc [0.3, 0.4], U [0.4, 0.7]: U starts rounding at the end of the vowel (0.3;
  // 120 ms before 0.4 would be 0.28, inside the E), and is fully round at 0.4 + 0.035.
  std::vector<MouthSegment> s = {{Position::kE, 0, 0.3}, {Position::kEtc, 0.3, 0.4}, {Position::kU, 0.4, 0.7}};
  auto e = mouthEntries(s, {});
  ASSERT_EQ(e.size(), 3u);
  EXPECT_NEAR(e[2].start, 0.3, 1e-9);
  EXPECT_NEAR(e[2].fade_in, 0.135, 1e-9);
  // The consonant itself keeps its centred fades (the previous boundary's fade is 70 ms).
  EXPECT_NEAR(e[1].start, 0.265, 1e-9);
}

TEST(LetterToSound, CommonSpellings) {
  using V = std::vector<std::string>;
  EXPECT_EQ(letterToSound("cat"), (V{"K", "AE", "T"}));
  EXPECT_EQ(letterToSound("name"), (V{"N", "EY", "M"}));
  EXPECT_EQ(letterToSound("city"), (V{"S", "IH", "T", "IY"}));
  EXPECT_EQ(letterToSound("phone"), (V{"F", "OW", "N"}));
  EXPECT_EQ(letterToSound("knight"), (V{"N", "AY", "T"}));
  EXPECT_EQ(letterToSound("ship"), (V{"SH", "IH", "P"}));
}

TEST(DurationModel, KlattDurationsScaledToTheRate) {
  // "ma pa" = M AA P AA: Klatt's 70 + 240 + 90 + 240 = 640 ms; two words at 120 words per minute
  // take 1 s, so every phoneme is 1 / 0.64 times Klatt's; 0.2 s of silence before.
  std::vector<Pronounced> w = {{{"ma", {}, 0}, {"M", "AA"}, false}, {{"pa", {}, 0}, {"P", "AA"}, false}};
  Transcription t = durationModel(w, 120);
  ASSERT_EQ(t.phones.size(), 4u);
  double k = 1 / 0.64;
  EXPECT_NEAR(t.phones[0].start, 0.2, 1e-12);
  EXPECT_NEAR(t.phones[0].end, 0.2 + 0.07 * k, 1e-12);
  EXPECT_NEAR(t.phones[3].end, 1.2, 1e-12);
  EXPECT_NEAR(t.duration, 1.4, 1e-12);
  EXPECT_NEAR(t.words[1].start, 0.2 + 0.31 * k, 1e-12);
}

TEST(Rhubarb, TsvByHand) {
  std::vector<MouthSegment> s = {{Position::kRest, 0, 0.2}, {Position::kMBP, 0.2, 0.3}, {Position::kAI, 0.3, 0.6},
                                 {Position::kRest, 0.6, 1}};
  EXPECT_EQ(writeRhubarbTsv(s, 1), "0.000\tX\n0.200\tA\n0.300\tD\n0.600\tX\n1.000\tX\n");
}

TEST(ShapeMap, ParsesTermsAndReportsPlaces) {
  DiagnosticSink sink;
  auto m = parseShapeMap("AI jaw 0.9 smile 0.1\nMBP lips\n", "s.shapes", sink);
  ASSERT_TRUE(m);
  ASSERT_EQ(m->terms[static_cast<int>(Position::kAI)].size(), 2u);
  EXPECT_EQ(m->terms[static_cast<int>(Position::kAI)][1].expression, "smile");
  EXPECT_DOUBLE_EQ(m->terms[static_cast<int>(Position::kAI)][0].weight, 0.9);
  EXPECT_EQ(sink.warningCount(), 6u);  // E, O, U, etc, FV, L keep still
  DiagnosticSink bad;
  EXPECT_FALSE(parseShapeMap("AI jaw\n  XY lips\n", "b.shapes", bad));
  EXPECT_EQ(formatDiagnostic(bad.diagnostics()[0]).rfind("b.shapes:2:3: error: unknown mouth position 'XY'", 0), 0u);
}

// The libraries speech loads at first use (dynlib.h): one that is missing, or a function it does
// not have, gives a message naming the file, the package and the function; a present one (libm)
// gives its functions.
TEST(DynamicLibrary, MissingLibraryAndFunctionAreNamed) {
  detail::DynamicLibrary missing("libiface-no-such-library.so.7", "iface-no-such-package");
  std::size_t (*fn)(const char*) = nullptr;
  missing.find(fn, "strlen");
  EXPECT_EQ(fn, nullptr);
  EXPECT_NE(missing.error().find("cannot load libiface-no-such-library.so.7"), std::string::npos) << missing.error();
  EXPECT_NE(missing.error().find("iface-no-such-package"), std::string::npos) << missing.error();

  detail::DynamicLibrary m("libm.so.6", "libc6");
  double (*cosine)(double) = nullptr;
  m.find(cosine, "cos");
  ASSERT_NE(cosine, nullptr) << m.error();
  EXPECT_EQ(cosine(0.0), 1.0);
  EXPECT_TRUE(m.error().empty()) << m.error();
  int (*none)() = nullptr;
  m.find(none, "iface_no_such_function");
  EXPECT_EQ(none, nullptr);
  EXPECT_NE(m.error().find("libm.so.6 has no function iface_no_such_function"), std::string::npos) << m.error();
}

}  // namespace
}  // namespace iface::speech
