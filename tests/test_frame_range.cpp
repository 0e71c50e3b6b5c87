// Frame ranges as studios type them.
#include "feathers/io/frame_range.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace {

using feathers::InputError;
using feathers::parse_frame_range;

std::vector<int> v(std::initializer_list<int> l) { return l; }

TEST(FrameRange, SingleFrame) { EXPECT_EQ(parse_frame_range("7"), v({7})); }

TEST(FrameRange, Range) { EXPECT_EQ(parse_frame_range("1-5"), v({1, 2, 3, 4, 5})); }

TEST(FrameRange, Step) {
  EXPECT_EQ(parse_frame_range("1-10x3"), v({1, 4, 7, 10}));
  EXPECT_EQ(parse_frame_range("1-9x2"), v({1, 3, 5, 7, 9}));
  EXPECT_EQ(parse_frame_range("1-10:4"), v({1, 5, 9}));
}

TEST(FrameRange, ListsAreSortedWithoutRepeats) {
  EXPECT_EQ(parse_frame_range("1,5,10-12"), v({1, 5, 10, 11, 12}));
  EXPECT_EQ(parse_frame_range("10-12, 1, 11"), v({1, 10, 11, 12}));
}

TEST(FrameRange, NegativeFrames) {
  EXPECT_EQ(parse_frame_range("-3--1"), v({-3, -2, -1}));
  EXPECT_EQ(parse_frame_range("-2-1"), v({-2, -1, 0, 1}));
}

void expect_error(const std::string& text, const std::string& fragment) {
  try {
    parse_frame_range(text);
    FAIL() << "'" << text << "' was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("frame range '" + text + "'"), std::string::npos) << what;
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
  }
}

TEST(FrameRange, Errors) {
  expect_error("", "empty");
  expect_error("a", "expected a frame number");
  expect_error("1-", "expected the last frame");
  expect_error("1-10x", "expected a step");
  expect_error("1-10x0", "at least 1");
  expect_error("10-1", "comes before");
  expect_error("1;2", "unexpected ';'");
  expect_error("1,", "expected a frame number");
  expect_error("1-99999999999", "within");
}

TEST(FrameRange, RefusesHugeRanges) {
  expect_error("1-100000000", "more than");
  EXPECT_EQ(parse_frame_range("1-3", 3).size(), 3u);
  EXPECT_THROW(parse_frame_range("1-4", 3), InputError);
}

}  // namespace
