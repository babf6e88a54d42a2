// The sample validators: what each reader drops before a loop sees it.
#include "engram/components/goal_image.hpp"
#include "engram/components/messages.hpp"

#include <gtest/gtest.h>

#include <limits>

using namespace engram;
using components::percept_ok;

namespace {
msg::Percept percept(std::uint32_t node, std::vector<std::uint32_t> nodes, std::vector<float> dists) {
  msg::Percept p;
  p.node(node);
  p.distance(dists.empty() ? 0.0f : dists[0]);
  p.match_nodes(nodes);
  p.match_distances(dists);
  return p;
}
}  // namespace

TEST(Messages, PerceptMatchesMustBeInRangeFiniteAndNearestFirst) {
  EXPECT_TRUE(percept_ok(percept(3, {3, 1}, {0.5f, 0.7f}), 8));
  EXPECT_TRUE(percept_ok(percept(3, {}, {}), 8));
  EXPECT_FALSE(percept_ok(percept(8, {8}, {0.5f}), 8));                  // node beyond the memory
  EXPECT_FALSE(percept_ok(percept(3, {3, 9}, {0.5f, 0.7f}), 8));         // a match beyond it
  EXPECT_FALSE(percept_ok(percept(3, {1, 3}, {0.5f, 0.7f}), 8));         // matches[0] is not the winner
  EXPECT_FALSE(percept_ok(percept(3, {3, 1}, {0.7f, 0.5f}), 8));         // not nearest first
  EXPECT_FALSE(percept_ok(percept(3, {3, 1}, {0.5f}), 8));               // lengths disagree
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(percept_ok(percept(3, {3, 1}, {0.5f, nan}), 8));
  EXPECT_FALSE(percept_ok(percept(3, {3}, {-1.0f}), 8));
  msg::Percept p = percept(3, {3}, {0.5f});
  p.has_pose(true);
  p.pose().off_x(std::numeric_limits<float>::infinity());
  EXPECT_FALSE(percept_ok(p, 8));
}

TEST(Messages, FramesAndGoalImagesMustHaveTheBytesTheirSizeSays) {
  msg::Frame f;
  f.width(4);
  f.height(2);
  f.encoding(msg::RGB8);
  f.data().resize(24);
  EXPECT_TRUE(components::frame_ok(f));
  f.data().resize(23);
  EXPECT_FALSE(components::frame_ok(f));
  f.data().resize(24);
  f.encoding(static_cast<msg::Encoding>(7));
  EXPECT_FALSE(components::frame_ok(f));
  f.encoding(msg::RGB8);
  f.width(0);
  EXPECT_FALSE(components::frame_ok(f));

  msg::Goal g;
  g.kind(msg::GOAL_NODE);
  g.node(511);
  EXPECT_TRUE(components::goal_ok(g, 512));
  g.node(512);
  EXPECT_FALSE(components::goal_ok(g, 512));
  g.kind(static_cast<msg::GoalKind>(9));
  EXPECT_FALSE(components::goal_ok(g, 512));
  g.kind(msg::GOAL_IMAGE);
  g.width(2);
  g.height(2);
  g.encoding(msg::GRAY8);
  g.image().resize(4);
  EXPECT_TRUE(components::goal_ok(g, 512));
}

TEST(Messages, EnumsAndNodeIdsOutOfRangeAreRefused) {
  msg::Override o;
  o.action(static_cast<msg::Action>(99));
  EXPECT_FALSE(components::override_ok(o));
  msg::ModeRequest m;
  m.mode(static_cast<msg::Mode>(4));
  EXPECT_FALSE(components::mode_ok(m));
  m.mode(msg::MODE_SEEK);
  EXPECT_TRUE(components::mode_ok(m));
  msg::NodeMerge nm;
  nm.kept(2);
  nm.removed(2);
  EXPECT_FALSE(components::merge_ok(nm, 8));  // a node merged into itself
  nm.removed(7);
  EXPECT_TRUE(components::merge_ok(nm, 8));
  msg::Locate l;
  l.node(8);
  EXPECT_FALSE(components::locate_ok(l, 8));
  msg::GoalNode gn;
  gn.valid(false);
  gn.node(1000);
  EXPECT_TRUE(components::goal_node_ok(gn, 8));  // "no node" carries no id
  gn.valid(true);
  EXPECT_FALSE(components::goal_node_ok(gn, 8));
}

// Found by reading for the fuzz targets: a 20000 x 1 photo shrank to 640 x 0
// and OpenCV's resize threw, ending engram-console with an uncaught exception.
TEST(GoalImage, AVeryThinPhotoKeepsOnePixelAndBytesThatAreNoImageAreRefused) {
  cv::Mat wide(1, 20000, CV_8UC3, cv::Scalar(10, 20, 30));
  std::vector<std::uint8_t> png;
  ASSERT_TRUE(cv::imencode(".png", wide, png));
  auto img = components::decode_goal_image(png, "wide.png");
  ASSERT_TRUE(img) << img.error().message;
  EXPECT_EQ(img.value().cols, 640);
  EXPECT_EQ(img.value().rows, 1);
  EXPECT_EQ(img.value().at<cv::Vec3b>(0, 0), cv::Vec3b(30, 20, 10));  // BGR file, RGB out

  auto bad = components::decode_goal_image({'n', 'o', 't', ' ', 'p', 'n', 'g'}, "x.png");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, 2);
  EXPECT_NE(bad.error().message.find("x.png is not a readable image"), std::string::npos);
  EXPECT_FALSE(components::decode_goal_image({}, "empty.png"));
}

// Found by fuzz_goal_image: bytes with "DICM" at offset 128 went from
// cv::imdecode to GDCM, which aborted the process on a malformed file (the
// web console's upload and engram-console both decode goal photos). Only
// PNG, JPEG, BMP and WebP files reach OpenCV now; others are refused with
// a message, and those four still decode.
TEST(GoalImage, OnlyPhotoFormatsReachTheDecoder) {
  std::vector<std::uint8_t> dicom(132, 0);
  dicom[0] = '#';
  dicom[1] = '?';
  dicom[128] = 'D';
  dicom[129] = 'I';
  dicom[130] = 'C';
  dicom[131] = 'M';
  dicom.push_back('R');
  auto refused = components::decode_goal_image(dicom, "scan.dcm");
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, 2);
  EXPECT_NE(refused.error().message.find("scan.dcm is not a readable image (a goal image is PNG, JPEG, BMP or WebP)"),
            std::string::npos)
      << refused.error().message;
  // A TIFF header in front of the same bytes is refused too (TIFF's decoder comes after GDCM's).
  std::vector<std::uint8_t> tiff = dicom;
  tiff[0] = 'I';
  tiff[1] = 'I';
  tiff[2] = 42;
  tiff[3] = 0;
  EXPECT_FALSE(components::decode_goal_image(tiff, "scan.tif"));
  cv::Mat photo(30, 40, CV_8UC3, cv::Scalar(10, 20, 30));
  for (const char* ext : {".png", ".jpg", ".bmp", ".webp"}) {
    std::vector<std::uint8_t> bytes;
    if (!cv::imencode(ext, photo, bytes)) continue;  // an encoder this OpenCV lacks
    ASSERT_TRUE(components::goal_image_format_ok(bytes)) << ext;
    auto img = components::decode_goal_image(bytes, std::string("photo") + ext);
    ASSERT_TRUE(img) << img.error().message;
    EXPECT_EQ(img.value().cols, 40);
    EXPECT_EQ(img.value().rows, 30);
  }
}
