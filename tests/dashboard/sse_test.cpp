#include "dashboard/sse.h"

#include <gtest/gtest.h>

namespace wingman::dashboard {
namespace {

TEST(Sse, EventFraming) {
  EXPECT_EQ(SseEvent("points", "{\"a\":1}", 7), "event: points\nid: 7\ndata: {\"a\":1}\n\n");
  EXPECT_EQ(SseEvent("x", "one\ntwo\r\nthree"), "event: x\ndata: one\ndata: two\ndata: three\n\n");
  EXPECT_EQ(SseEvent("", ""), "data: \n\n");
  EXPECT_EQ(SseComment("keep\nalive"), ": keep alive\n\n");
  EXPECT_EQ(SseRetry(1500), "retry: 1500\n\n");
  EXPECT_THROW(SseEvent("a\nb", "x"), std::invalid_argument);
}

TEST(Sse, ParserReadsBackWhatTheServerWrites) {
  const std::string stream = SseRetry(1000) + SseComment("hello") +
                             SseEvent("snapshot", "{\"runs\":[]}", 1) +
                             SseEvent("points", "line 1\nline 2", 2) + SseEvent("tick", "{}");
  // Fed one byte at a time: framing must not depend on how TCP splits the stream.
  SseParser parser;
  std::vector<SseMessage> got;
  for (char c : stream) {
    for (auto& m : parser.Feed(std::string_view(&c, 1))) got.push_back(std::move(m));
  }
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].type, "snapshot");
  EXPECT_EQ(got[0].data, "{\"runs\":[]}");
  EXPECT_EQ(got[0].id, "1");
  EXPECT_EQ(got[1].data, "line 1\nline 2");
  EXPECT_EQ(got[2].type, "tick");
  EXPECT_EQ(got[2].id, "2");  // the last event id carries over, as in EventSource
}

TEST(Sse, ParserHandlesCrLfAndFieldsWithoutSpace) {
  SseParser parser;
  auto got = parser.Feed("event:a\r\ndata:x\r\ndata: y\r\n\r\ndata: z\r\rignored-field: 1\n");
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].type, "a");
  EXPECT_EQ(got[0].data, "x\ny");
  EXPECT_EQ(got[1].type, "message");
  EXPECT_EQ(got[1].data, "z");
  // An incomplete event is held until its blank line arrives.
  EXPECT_TRUE(parser.Feed("data: partial\n").empty());
  got = parser.Feed("\n");
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].data, "partial");
}

}  // namespace
}  // namespace wingman::dashboard
