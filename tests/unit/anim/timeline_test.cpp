// Timelines: frame counts, the CSV and JSON forms, by hand.
#include "iface/anim/timeline.h"

#include <gtest/gtest.h>

#include "unit/anim/helpers.h"

namespace iface::anim {
namespace {

TEST(Timeline, FrameCount) {
  EXPECT_EQ(frameCount(30, 1), 31u);  // 0, 1/30, ..., 30/30
  EXPECT_EQ(frameCount(24, 0.5), 13u);
  EXPECT_EQ(frameCount(30, 0.1), 4u);  // 0.1 * 30 = 3.0000000000000004: 0, 1/30, 2/30, 3/30
  EXPECT_EQ(frameCount(10, 0), 1u);
  EXPECT_EQ(frameCount(3, 1.0 / 3.0), 2u);
}

class TimelineTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // a fades in over 1 s; b is 0.25 from 0.5 s.
    lib_ =
        test::makeLibrary({"a", "b"}, "", "Action Ramp 0 inf 0\na 0 1 inf 0 constant 1\nb 0.5 0 inf 0 constant 0.25\n");
    DiagnosticSink sink;
    auto s = loadScript("group g alpha 0\nat 0 start Ramp in g\n", "t.script", *lib_, sink);
    ASSERT_TRUE(s) << sink.formatAll();
    script_ = *s;
  }
  std::shared_ptr<ActionLibrary> lib_;
  Script script_;
};

TEST_F(TimelineTest, Csv) {
  auto tl = renderTimeline(lib_, script_, 2, 1);
  std::string csv;
  appendTimelineCsv(csv, tl);
  EXPECT_EQ(csv, "time,a,b\n0,0,0\n0.5,0.5,0.25\n1,1,0.25\n");
}

TEST_F(TimelineTest, Json) {
  auto tl = renderTimeline(lib_, script_, 4, 0.25);
  std::string json;
  appendTimelineJson(json, tl);
  EXPECT_EQ(json,
            "{\"fps\":4,\"names\":[\"a\",\"b\"],\"frames\":[{\"time\":0,\"weights\":[0,0]},"
            "{\"time\":0.25,\"weights\":[0.25,0]}]}\n");
  std::string line;
  appendFrameJson(line, 1.5, tl.frame(1));
  EXPECT_EQ(line, "{\"time\":1.5,\"weights\":[0.25,0]}");
  std::string names;
  appendNamesJson(names, tl.names);
  EXPECT_EQ(names, "{\"names\":[\"a\",\"b\"]}");
}

}  // namespace
}  // namespace iface::anim
