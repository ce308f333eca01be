#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/grasping/detail/binary_io.hpp"
#include "tipgrasp/kinematics/configuration_sampling.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"
#include "tipgrasp/learning/kdtree_heuristic.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::learning;

const std::string kUrdf = std::string(TIPGRASP_DATA_DIR) + "/hands/sdh/sdh.urdf";

struct Hand {
  kinematics::HandModel model = kinematics::HandModel::fromUrdfFile(kUrdf);
  kinematics::SelfCollisionChecker checker{model};
};
const Hand& hand() {
  static const Hand h;
  return h;
}

// 200 queries with the codes of fresh random configurations: the heuristic's answer is the nearest stored
// code by brute force (its configuration, and minus its distance as the score).
void expectAnswersAsBruteForce(const KdTreeHeuristic& h, std::uint64_t seed) {
  Rng rng(seed);
  kinematics::HandData d(hand().model);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd q = kinematics::sampleUniformConfiguration(hand().model, rng);
    const GraspCode code =
        computeGraspCode(kinematics::fingertipContacts(hand().model, q, d), h.codeOptions());
    Eigen::Index best;
    const double d2 = (h.codes().colwise() - code.values).colwise().squaredNorm().minCoeff(&best);
    const auto est = h.evaluate(code);
    EXPECT_NEAR(est.score, -std::sqrt(d2), 1e-12);
    EXPECT_EQ(est.q, Eigen::VectorXd(h.configurations().col(best)));
  }
}

TEST(KdTreeHeuristic, NearestNeighbourMatchesBruteForce) {
  const auto h = KdTreeHeuristic::build(hand().model, hand().checker, {3000, 2, 10.0});
  ASSERT_EQ(h->numSamples(), 3000u);
  expectAnswersAsBruteForce(*h, 3);
}

TEST(KdTreeHeuristic, StoredCodesAreTheCodesOfStoredConfigurationsAndAllAreFree) {
  const auto h = KdTreeHeuristic::build(hand().model, hand().checker, {500, 4, 10.0});
  kinematics::HandData d(hand().model);
  for (Eigen::Index i = 0; i < h->configurations().cols(); ++i) {
    const Eigen::VectorXd q = h->configurations().col(i);
    const auto tips = kinematics::fingertipContacts(hand().model, q, d);
    EXPECT_FALSE(hand().checker.inCollision(d));
    EXPECT_LT((computeGraspCode(tips, h->codeOptions()).values - h->codes().col(i)).norm(), 1e-12);
    // A stored configuration is its own nearest neighbour: R = 0.
    EXPECT_NEAR(h->evaluate(computeGraspCode(tips, h->codeOptions())).score, 0.0, 1e-12);
  }
  EXPECT_GT(h->rejectionRate(), 0.3);
}

TEST(KdTreeHeuristic, CacheIsKeyedByTheHandsContent) {
  const auto dir = std::filesystem::temp_directory_path() / ("tipgrasp_kd_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  bool loaded = true;
  const KdTreeHeuristicOptions o{800, 5, 10.0};
  const auto a = KdTreeHeuristic::loadOrBuild(hand().model, hand().checker, o, dir, &loaded);
  EXPECT_FALSE(loaded);
  const auto b = KdTreeHeuristic::loadOrBuild(hand().model, hand().checker, o, dir, &loaded);
  EXPECT_TRUE(loaded);
  EXPECT_EQ(a->configurations(), b->configurations());
  EXPECT_EQ(a->codes(), b->codes());
  // A changed URDF (one link length) never reuses the stale cache.
  std::ifstream in(kUrdf);
  std::string urdf((std::istreambuf_iterator<char>(in)), {});
  urdf.replace(urdf.find("0.0865"), 6, "0.0900");
  std::ifstream sin(std::string(TIPGRASP_DATA_DIR) + "/hands/sdh/sdh.hand.json");
  const std::string side((std::istreambuf_iterator<char>(sin)), {});
  const auto changed = kinematics::HandModel::fromUrdfString(urdf, side);
  const kinematics::SelfCollisionChecker cc(changed);
  KdTreeHeuristic::loadOrBuild(changed, cc, o, dir, &loaded);
  EXPECT_FALSE(loaded);
  // Corrupt files are rebuilt, not trusted.
  for (const auto& e : std::filesystem::directory_iterator(dir)) std::filesystem::resize_file(e.path(), 100);
  KdTreeHeuristic::loadOrBuild(hand().model, hand().checker, o, dir, &loaded);
  EXPECT_FALSE(loaded);
  std::filesystem::remove_all(dir);
}

// The cache stores nanoflann's index with the samples: the loaded index answers as brute force does, and a
// stored index that does not fit its samples (a sample index repeated, checksum made to match) is rebuilt.
TEST(KdTreeHeuristic, StoredIndexAnswersAsBruteForceAndAStaleOneIsRebuilt) {
  const auto dir = std::filesystem::temp_directory_path() / ("tipgrasp_kdi_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const KdTreeHeuristicOptions o{2000, 7, 10.0};
  bool loaded = false;
  KdTreeHeuristic::loadOrBuild(hand().model, hand().checker, o, dir, &loaded);
  const auto h = KdTreeHeuristic::loadOrBuild(hand().model, hand().checker, o, dir, &loaded);
  ASSERT_TRUE(loaded);
  expectAnswersAsBruteForce(*h, 11);
  // The index follows the samples and codes: its vAcc (N sample indices, after its size) starts right after
  // the root's bounding box; repeat its first entry and make the checksum fit again.
  std::filesystem::path file;
  for (const auto& e : std::filesystem::directory_iterator(dir)) file = e.path();
  std::ifstream in(file, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
  in.close();
  const std::size_t rows_q = 7, rows_c = 6, n = o.num_samples;
  const std::size_t index_at = 8 + 4 * 8 + 8 * (rows_q + rows_c) * n + 8;  // magic, key+sizes, data, size
  // nanoflann's saveIndex: m_size (8), dim (4), the bounding box (a size, 8, and dim intervals of 16), the
  // leaf size (8), then vAcc (a size, 8, and the indices).
  const std::size_t vacc_at = index_at + 8 + 4 + 8 + 16 * rows_c + 8 + 8;
  std::uint64_t first = 0, second = 0;
  std::memcpy(&first, bytes.data() + vacc_at, 8);
  std::memcpy(&second, bytes.data() + vacc_at + 8, 8);
  ASSERT_LT(first, n);
  ASSERT_LT(second, n);
  std::memcpy(bytes.data() + vacc_at + 8, &first, 8);
  const std::uint64_t sum = grasping::detail::wordChecksum(bytes.data(), bytes.size() - 8);
  std::memcpy(bytes.data() + bytes.size() - 8, &sum, 8);
  std::ofstream(file, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  const auto rebuilt = KdTreeHeuristic::loadOrBuild(hand().model, hand().checker, o, dir, &loaded);
  EXPECT_FALSE(loaded);
  EXPECT_EQ(rebuilt->codes(), h->codes());
  std::filesystem::remove_all(dir);
}

TEST(KdTreeHeuristic, WrongCodeSizeIsRefused) {
  const auto h = KdTreeHeuristic::build(hand().model, hand().checker, {100, 1, 10.0});
  EXPECT_THROW(h->evaluate(GraspCode{Eigen::VectorXd::Zero(12)}), InvalidArgument);
  EXPECT_THROW(KdTreeHeuristic::build(hand().model, hand().checker, {0, 1, 10.0}), InvalidArgument);
}

}  // namespace
