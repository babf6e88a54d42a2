#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

#include "engram/clustering/memory.hpp"
#include "engram/planner/markov_chain.hpp"

using namespace engram;
using namespace engram::clustering;
using namespace engram::planner;
namespace fs = std::filesystem;

namespace {
std::string tmp(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "engram_mem_" + std::to_string(getpid());
  fs::create_directories(dir);
  return dir + "/" + name;
}
std::vector<char> read_all(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}
void write_all(const std::string& p, const std::vector<char>& v) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(v.data(), static_cast<std::streamsize>(v.size()));
}
std::unique_ptr<Clusterer> trained(ClustererKind kind, int dims, std::uint32_t nodes) {
  ClustererConfig cfg;
  cfg.kind = kind;
  cfg.nodes = nodes;
  auto c = std::move(make_clusterer(cfg, dims).value());
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0, 1);
  std::vector<float> x(static_cast<std::size_t>(dims));
  for (int i = 0; i < 200; ++i) {
    for (auto& v : x) v = u(rng);
    (void)c->learn(x.data());
  }
  return c;
}
}  // namespace

TEST(MemoryFiles, ClustererRoundTripIsExact) {
  for (auto kind : {ClustererKind::Touzet, ClustererKind::Kohonen, ClustererKind::Bsoc}) {
    auto a = trained(kind, 6, 16);
    const auto path = tmp(std::string("rt_") + to_string(kind) + ".mem");
    ASSERT_TRUE(save_clusterer(path, *a));
    ClustererConfig cfg;
    cfg.kind = kind;
    cfg.nodes = 16;
    auto b = std::move(make_clusterer(cfg, 6).value());
    auto st = load_clusterer(path, *b);
    ASSERT_TRUE(st) << st.error().message;
    ASSERT_EQ(b->node_count(), a->node_count());
    EXPECT_EQ(b->steps(), a->steps());
    for (std::uint32_t i = 0; i < a->node_count(); ++i) {
      EXPECT_EQ(b->count(i), a->count(i));
      for (int j = 0; j < 6; ++j) EXPECT_EQ(b->prototype(i)[j], a->prototype(i)[j]);
    }
    // And they go on learning identically (BSOC's derived state was rebuilt).
    const float x[6] = {0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f};
    EXPECT_EQ(a->learn(x).node, b->learn(x).node);
  }
}

TEST(MemoryFiles, ChainRoundTripIsExact) {
  MarkovChain a({8, 3, 4});
  std::mt19937 rng(2);
  for (int i = 0; i < 500; ++i) a.record(static_cast<std::uint32_t>(rng() % 8), static_cast<std::uint32_t>(rng() % 3), static_cast<std::uint32_t>(rng() % 8));
  const auto path = tmp("chain.mem");
  ASSERT_TRUE(save_chain(path, a));
  MarkovChain b({8, 3, 4});
  ASSERT_TRUE(load_chain(path, b));
  for (std::uint32_t i = 0; i < 8; ++i)
    for (std::uint32_t k = 0; k < 3; ++k) {
      EXPECT_EQ(a.total(i, k), b.total(i, k));
      for (std::uint32_t j = 0; j < 8; ++j) EXPECT_EQ(a.count(i, k, j), b.count(i, k, j));
    }
}

TEST(MemoryFiles, EachDamageIsRefusedWithItsMessageAndFileUntouched) {
  auto a = trained(ClustererKind::Touzet, 6, 16);
  const auto path = tmp("damage.mem");
  ASSERT_TRUE(save_clusterer(path, *a));
  const auto good = read_all(path);
  ClustererConfig cfg;
  cfg.kind = ClustererKind::Touzet;
  cfg.nodes = 16;
  auto target = std::move(make_clusterer(cfg, 6).value());

  auto expect_refused = [&](const std::vector<char>& bytes, const std::string& msg) {
    const auto p = tmp("bad.mem");
    write_all(p, bytes);
    const auto before = read_all(p);
    auto st = load_clusterer(p, *target);
    ASSERT_FALSE(st) << msg;
    EXPECT_NE(st.error().message.find(msg), std::string::npos) << st.error().message;
    EXPECT_EQ(read_all(p), before);           // the file is left as it was
    EXPECT_EQ(target->node_count(), 0u);      // and the memory was not half-loaded
  };
  expect_refused(std::vector<char>(good.begin(), good.end() - 10), "truncated");
  auto flipped = good;
  flipped[flipped.size() - 5] ^= 0x5A;
  expect_refused(flipped, "corrupted (checksum mismatch)");
  auto magic = good;
  magic[0] = 'X';
  expect_refused(magic, "not an engram memory file");
  auto version = good;
  version[8] = 9;
  expect_refused(version, "format version 9");
  auto older = good;
  older[8] = 1;  // the first wave's format: no record of the features
  expect_refused(older, "format version 1, this build reads version 2 (an older memory: it cannot be converted");
  expect_refused({}, "not an engram memory file");

  // Mismatched configuration: kind, dimensions, node count.
  ClustererConfig k;
  k.kind = ClustererKind::Kohonen;
  k.nodes = 16;
  auto koh = std::move(make_clusterer(k, 6).value());
  auto st = load_clusterer(path, *koh);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("holds a touzet memory, this clusterer is kohonen"), std::string::npos);
  auto dims = std::move(make_clusterer(cfg, 7).value());
  st = load_clusterer(path, *dims);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("feature dimensions 6 in the file, 7 configured"), std::string::npos);
  ClustererConfig n = cfg;
  n.nodes = 25;
  auto nodes = std::move(make_clusterer(n, 6).value());
  st = load_clusterer(path, *nodes);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("16 nodes in the file, 25 configured"), std::string::npos);
  // A chain file where a clusterer is expected.
  MarkovChain chain({16, 3, 4});
  const auto cpath = tmp("chain2.mem");
  ASSERT_TRUE(save_chain(cpath, chain));
  st = load_clusterer(cpath, *target);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("holds a 'markov-chain', expected a 'clusterer'"), std::string::npos);
  MarkovChain other({16, 4, 4});
  st = load_chain(cpath, other);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("chain over 3 actions, 4 configured"), std::string::npos);
  EXPECT_EQ(read_all(path), good);
}

TEST(MemoryFiles, ASaveIntoAFolderNotMadeYetMakesIt) {
  auto a = trained(ClustererKind::Touzet, 6, 16);
  const auto dir = tmp("not-made-yet");
  fs::remove_all(dir);
  const auto path = dir + "/state/clustering.mem";
  ASSERT_TRUE(save_clusterer(path, *a));
  EXPECT_TRUE(fs::exists(path));
  fs::remove_all(dir);
}

TEST(MemoryFiles, OriginalSurvivesAFailedSave) {
  auto a = trained(ClustererKind::Touzet, 6, 16);
  const auto path = tmp("survive.mem");
  ASSERT_TRUE(save_clusterer(path, *a));
  const auto good = read_all(path);
  // Block the temp file the save writes first: a directory where it would go.
  const auto blocker = path + ".tmp." + std::to_string(getpid());
  fs::create_directories(blocker);
  auto b = trained(ClustererKind::Touzet, 6, 16);
  const float x[6] = {1, 1, 1, 1, 1, 1};
  (void)b->learn(x);
  auto st = save_clusterer(path, *b);
  EXPECT_FALSE(st);
  EXPECT_NE(st.error().message.find("cannot create"), std::string::npos) << st.error().message;
  EXPECT_EQ(read_all(path), good);
  fs::remove_all(blocker);
  // A missing file is a clear error too.
  auto missing = load_clusterer(tmp("nope.mem"), *b);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("cannot be read"), std::string::npos);
}

// A memory learned with one kind of feature vector is never read as another.
TEST(MemoryFiles, AMemoryLearnedWithOtherFeaturesIsRefusedNamingBoth) {
  ClustererConfig cfg;
  cfg.kind = ClustererKind::Bsoc;
  cfg.nodes = 8;
  auto a = std::move(make_clusterer(cfg, 6, "3x2 grey raw").value());
  std::vector<float> x(6, 0.5f);
  (void)a->learn(x.data());
  const auto path = tmp("tag.mem");
  ASSERT_TRUE(save_clusterer(path, *a));
  auto same = std::move(make_clusterer(cfg, 6, "3x2 grey raw").value());
  EXPECT_TRUE(load_clusterer(path, *same));
  auto other = std::move(make_clusterer(cfg, 6, "3x2 grey patch8").value());
  auto st = load_clusterer(path, *other);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("learned with features \"3x2 grey raw\", configured \"3x2 grey patch8\""),
            std::string::npos)
      << st.error().message;
  EXPECT_EQ(other->node_count(), 0u);
}

// Found by tests/fuzz/fuzz_memory_file (reproducers in tests/fuzz/corpus/):
// a prototype of huge but finite magnitude loaded, then its distances
// overflowed to infinity and BSOC's next merge indexed a node that does not
// exist; and an empty array read memcpy'd through a null pointer.
TEST(MemoryFiles, APrototypeOfImpossibleMagnitudeIsRefused) {
  ClustererConfig cfg;
  cfg.kind = ClustererKind::Bsoc;
  cfg.nodes = 4;
  auto a = std::move(make_clusterer(cfg, 2).value());
  const float x[2] = {0.25f, 0.75f};
  a->learn(x);
  std::vector<char> payload = a->serialize();
  const float marker = 0.25f, huge = 3e30f;
  bool patched = false;
  for (std::size_t i = 0; i + sizeof(float) <= payload.size() && !patched; ++i) {
    if (std::memcmp(&payload[i], &marker, sizeof marker) == 0) {
      std::memcpy(&payload[i], &huge, sizeof huge);
      patched = true;
    }
  }
  ASSERT_TRUE(patched);
  auto b = std::move(make_clusterer(cfg, 2).value());
  const Status st = b->deserialize(payload, "memory file m.mem");
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("beyond any feature value"), std::string::npos) << st.error().message;
  EXPECT_EQ(b->node_count(), 0u);  // nothing half-loaded

  // An empty array (here the feature tag "") reads back as empty.
  persist::BlobWriter w;
  w.put_string("");
  persist::BlobReader r(w.bytes().data(), w.bytes().size(), "blob");
  std::string s = "x";
  ASSERT_TRUE(r.get_string(s));
  EXPECT_TRUE(s.empty());
}
