// The sample validators: what each reader drops before a loop sees it.
#include "engram/components/goal_image.hpp"
#include "engram/planner/wire.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <iterator>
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
  // The picture's nearest nodes: in the memory, one distance each, nearest first.
  gn.node(3);
  gn.match_nodes({3, 5});
  gn.match_distances({0.5f, 0.7f});
  EXPECT_TRUE(components::goal_node_ok(gn, 8));
  gn.match_distances({0.5f});
  EXPECT_FALSE(components::goal_node_ok(gn, 8)) << "a node without its distance";
  gn.match_distances({0.7f, 0.5f});
  EXPECT_FALSE(components::goal_node_ok(gn, 8)) << "not nearest first";
  gn.match_distances({0.5f, std::numeric_limits<float>::quiet_NaN()});
  EXPECT_FALSE(components::goal_node_ok(gn, 8)) << "not a distance";
  gn.match_nodes({3, 9});
  gn.match_distances({0.5f, 0.7f});
  EXPECT_FALSE(components::goal_node_ok(gn, 8)) << "a node the memory does not have";
}

// Found by reading for the fuzz targets: a 20000 x 1 photo shrank to 640 x 0
// and OpenCV's resize threw, ending engram-console with an uncaught exception.
// Every help reason goes on the wire and back as itself, with the name the
// planner gives it; a value no reason has is refused.
TEST(Messages, EveryHelpReasonRoundTripsWithItsOneName) {
  int reasons = 0;
#define ENGRAM_CHECK_REASON(name, wire, idl)                                        \
  {                                                                                 \
    ++reasons;                                                                      \
    planner::HelpReason back = planner::HelpReason::None;                           \
    EXPECT_EQ(components::to_msg(planner::HelpReason::name), msg::idl);             \
    ASSERT_TRUE(components::from_msg(msg::idl, back));                              \
    EXPECT_EQ(back, planner::HelpReason::name);                                     \
    EXPECT_STREQ(components::help_name(msg::idl), wire);                            \
    EXPECT_STREQ(planner::to_string(planner::HelpReason::name), wire);              \
  }
  ENGRAM_HELP_REASONS(ENGRAM_CHECK_REASON)
#undef ENGRAM_CHECK_REASON
  EXPECT_EQ(reasons, 5);
  planner::HelpReason out = planner::HelpReason::None;
  EXPECT_FALSE(components::from_msg(static_cast<msg::HelpReason>(reasons), out));
  EXPECT_STREQ(components::help_name(static_cast<msg::HelpReason>(reasons)), "?");
}

TEST(Messages, MeasuredMotionMustBeFiniteAndWithinReason) {
  msg::ActuatorState s;
  EXPECT_TRUE(components::actuator_state_ok(s));  // no odometry
  s.has_odometry(true);
  s.odom_forward_m(0.5f);
  s.odom_turn_rad(-0.78f);
  EXPECT_TRUE(components::actuator_state_ok(s));
  s.odom_forward_m(std::numeric_limits<float>::quiet_NaN());
  EXPECT_FALSE(components::actuator_state_ok(s));
  s.odom_forward_m(1e6f);
  EXPECT_FALSE(components::actuator_state_ok(s));
  s.odom_forward_m(0.5f);
  s.odom_turn_rad(std::numeric_limits<float>::infinity());
  EXPECT_FALSE(components::actuator_state_ok(s));
  s.odom_turn_rad(7.0f);
  EXPECT_FALSE(components::actuator_state_ok(s));
}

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
    const auto claimed = components::goal_image_claimed_size(bytes);
    EXPECT_EQ(claimed.width, 40u) << ext;
    EXPECT_EQ(claimed.height, 30u) << ext;
    auto img = components::decode_goal_image(bytes, std::string("photo") + ext);
    ASSERT_TRUE(img) << img.error().message;
    EXPECT_EQ(img.value().cols, 40);
    EXPECT_EQ(img.value().rows, 30);
  }
  // A lossy WebP (a VP8 frame, where the default above is lossless VP8L) names its size too.
  std::vector<std::uint8_t> lossy;
  if (cv::imencode(".webp", photo, lossy, {cv::IMWRITE_WEBP_QUALITY, 80})) {
    const auto claimed = components::goal_image_claimed_size(lossy);
    EXPECT_EQ(claimed.width, 40u);
    EXPECT_EQ(claimed.height, 30u);
    EXPECT_TRUE(components::decode_goal_image(lossy, "photo.webp"));
  }
}

// Found by fuzz_goal_image: a 50-byte BMP whose header claims 15934 x 65535
// pixels made imdecode allocate 3 GB (OpenCV's own limit is 2^30 pixels).
// A header that claims more than 40 Mpixels, or no size, is refused before
// decoding; a photo of an ordinary size still decodes (test above).
TEST(GoalImage, AHeaderClaimingAHugeImageIsRefusedBeforeDecoding) {
  std::vector<std::uint8_t> bmp(50, 0x3e);
  bmp[0] = 'B';
  bmp[1] = 'M';
  const std::uint8_t info[] = {0x28, 0, 0, 0, 0x3e, 0x3e, 0, 0, 0xff, 0xff, 0, 0};  // size 40, 15934 x 65535
  std::copy(std::begin(info), std::end(info), bmp.begin() + 14);
  const auto claimed = components::goal_image_claimed_size(bmp);
  EXPECT_EQ(claimed.width, 15934u);
  EXPECT_EQ(claimed.height, 65535u);
  auto refused = components::decode_goal_image(bmp, "bomb.bmp");
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, 2);
  EXPECT_NE(refused.error().message.find("bomb.bmp claims 15934 x 65535 pixels"), std::string::npos) << refused.error().message;

  // A top-down BMP's negative height counts by its size, and a PNG's IHDR is read too.
  bmp[22] = 0x01;
  bmp[23] = 0x00;
  bmp[24] = 0xff;
  bmp[25] = 0xff;  // height -65535
  EXPECT_EQ(components::goal_image_claimed_size(bmp).height, 65535u);
  std::vector<std::uint8_t> png;
  ASSERT_TRUE(cv::imencode(".png", cv::Mat(2, 2, CV_8UC3, cv::Scalar(1, 2, 3)), png));
  png[16] = png[20] = 0x00;
  png[17] = png[21] = 0x01;  // 65536+ x 65536+
  EXPECT_FALSE(components::decode_goal_image(png, "big.png"));

  // A JPEG cut before its frame header names no size.
  std::vector<std::uint8_t> jpg;
  ASSERT_TRUE(cv::imencode(".jpg", cv::Mat(8, 8, CV_8UC3, cv::Scalar(1, 2, 3)), jpg));
  jpg.resize(20);
  auto cut = components::decode_goal_image(jpg, "cut.jpg");
  ASSERT_FALSE(cut);
  EXPECT_NE(cut.error().message.find("cut.jpg is not a readable image"), std::string::npos) << cut.error().message;
}
