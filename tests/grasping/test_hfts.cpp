#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numeric>

#include "temp_dir.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/hfts.hpp"
#include "tipgrasp/grasping/primitive_shapes.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::grasping;

const ObjectModel& jug() {
  static const ObjectModel m = ObjectModel::fromMesh("jug", makeFrustum(0.05, 0.04, 0.16));
  return m;
}

TEST(Hfts, ReferenceDepthAndLevelSizes) {
  const Hfts h = Hfts::build(jug());
  // N = 5000, b = 4, first level 4·3 = 12: floor(log_4(5000 / 3)) − 1 = 4 levels.
  EXPECT_EQ(h.numLevels(), 4);
  EXPECT_EQ(h.level(0).size(), 12u);
  for (int l = 1; l < h.numLevels(); ++l) {
    EXPECT_LE(h.level(l).size(), h.level(l - 1).size() * 4);
    EXPECT_GT(h.level(l).size(), h.level(l - 1).size() * 3);  // few nodes run out of points
  }
}

TEST(Hfts, EveryPointInExactlyOneLeafAndChildrenPartitionParents) {
  const Hfts h = Hfts::build(jug());
  const int n = static_cast<int>(jug().surfacePoints().cols());
  std::vector<int> seen(static_cast<std::size_t>(n), 0);
  for (int p : h.pointOrder()) ++seen[p];
  for (int c : seen) ASSERT_EQ(c, 1) << "pointOrder is not a permutation";
  std::vector<int> leaf_count(static_cast<std::size_t>(n), 0);
  for (int leaf : h.level(h.numLevels() - 1)) {
    const auto& nd = h.nodes()[leaf];
    EXPECT_EQ(nd.child_begin, nd.child_end);
    for (int i = nd.point_begin; i < nd.point_end; ++i) ++leaf_count[h.pointOrder()[i]];
  }
  for (int c : leaf_count) EXPECT_EQ(c, 1);
  for (std::size_t i = 0; i < h.nodes().size(); ++i) {
    const auto& nd = h.nodes()[i];
    if (nd.level == h.numLevels() - 1) continue;
    ASSERT_GT(nd.child_end, nd.child_begin) << "inner node " << i << " has no children";
    int cursor = nd.point_begin;
    for (int c = nd.child_begin; c < nd.child_end; ++c) {
      const auto& ch = h.nodes()[c];
      EXPECT_EQ(ch.parent, static_cast<int>(i));
      EXPECT_EQ(ch.level, nd.level + 1);
      EXPECT_EQ(ch.point_begin, cursor);
      EXPECT_GT(ch.point_end, ch.point_begin);
      cursor = ch.point_end;
    }
    EXPECT_EQ(cursor, nd.point_end);
  }
}

TEST(Hfts, RepresentativesAreMeansWithUnitNormalsAndMedoidsInside) {
  const Hfts h = Hfts::build(jug());
  const auto& P = jug().surfacePoints();
  for (std::size_t i = 1; i < h.nodes().size(); ++i) {
    const auto& nd = h.nodes()[i];
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    bool medoid_inside = false;
    for (int j = nd.point_begin; j < nd.point_end; ++j) {
      mean += P.col(h.pointOrder()[j]);
      medoid_inside = medoid_inside || h.pointOrder()[j] == nd.medoid;
    }
    EXPECT_LT((mean / (nd.point_end - nd.point_begin) - nd.p).norm(), 1e-12);
    EXPECT_NEAR(nd.n.norm(), 1.0, 1e-12);
    EXPECT_TRUE(medoid_inside);
  }
}

TEST(Hfts, FirstLevelClustersAreKMeansFixedPoints) {
  // After Lloyd converges every point is nearest (in [w·p, n]) to its own cluster's mean.
  const HftsOptions o;
  const Hfts h = Hfts::build(jug(), o);
  const auto& P = jug().surfacePoints();
  const auto& N = jug().surfaceNormals();
  const auto top = h.level(0);
  std::vector<Eigen::Matrix<double, 6, 1>> centre;
  for (int t : top) {
    Eigen::Matrix<double, 6, 1> c = Eigen::Matrix<double, 6, 1>::Zero();
    const auto& nd = h.nodes()[t];
    for (int j = nd.point_begin; j < nd.point_end; ++j)
      c += (Eigen::Matrix<double, 6, 1>() << o.position_weight * P.col(h.pointOrder()[j]),
            N.col(h.pointOrder()[j]))
               .finished();
    centre.push_back(c / (nd.point_end - nd.point_begin));
  }
  int nearest_own = 0, total = 0;
  for (std::size_t t = 0; t < top.size(); ++t) {
    const auto& nd = h.nodes()[top[t]];
    for (int j = nd.point_begin; j < nd.point_end; ++j, ++total) {
      Eigen::Matrix<double, 6, 1> x;
      x << o.position_weight * P.col(h.pointOrder()[j]), N.col(h.pointOrder()[j]);
      std::size_t best = 0;
      for (std::size_t c = 1; c < centre.size(); ++c)
        if ((x - centre[c]).squaredNorm() < (x - centre[best]).squaredNorm()) best = c;
      nearest_own += best == t;
    }
  }
  EXPECT_GT(double(nearest_own) / total, 0.99);
}

TEST(Hfts, SameSeedSameHierarchy) {
  const Hfts a = Hfts::build(jug()), b = Hfts::build(jug());
  EXPECT_EQ(a.pointOrder(), b.pointOrder());
  HftsOptions o;
  o.seed = 9;
  EXPECT_NE(Hfts::build(jug(), o).pointOrder(), a.pointOrder());
}

TEST(Hfts, CacheRoundTripsAndRebuildsWhenCorruptOrStale) {
  const test::TempDir dir("hfts");
  bool loaded = true;
  const Hfts a = Hfts::loadOrBuild(jug(), {}, dir.path(), &loaded);
  EXPECT_FALSE(loaded);
  const Hfts b = Hfts::loadOrBuild(jug(), {}, dir.path(), &loaded);
  EXPECT_TRUE(loaded);
  EXPECT_EQ(a.pointOrder(), b.pointOrder());
  ASSERT_EQ(a.nodes().size(), b.nodes().size());
  for (std::size_t i = 0; i < a.nodes().size(); ++i) EXPECT_EQ(a.nodes()[i].p, b.nodes()[i].p);
  // Corrupt one byte: the checksum fails, the hierarchy is rebuilt, not trusted.
  const auto file = *std::filesystem::directory_iterator(dir.path());
  {
    std::fstream f(file.path(), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(100);
    f.put('\x7f');
  }
  Hfts::loadOrBuild(jug(), {}, dir.path(), &loaded);
  EXPECT_FALSE(loaded);
  // Truncate: rebuilt again.
  std::filesystem::resize_file(file.path(), 50);
  Hfts::loadOrBuild(jug(), {}, dir.path(), &loaded);
  EXPECT_FALSE(loaded);
  // Other options or another object: another key, never the stale file.
  HftsOptions o;
  o.position_weight = 5;
  EXPECT_NE(hftsKey(jug(), o), hftsKey(jug(), {}));
  const ObjectModel other = ObjectModel::fromMesh("box", makeBox(Eigen::Vector3d(0.05, 0.05, 0.1)));
  EXPECT_NE(hftsKey(other, {}), hftsKey(jug(), {}));
  EXPECT_FALSE(Hfts::load(file.path(), hftsKey(other, {})).has_value());
}

TEST(Hfts, BadOptionsAndTooFewPointsAreRefused) {
  HftsOptions o;
  o.branching = 1;
  EXPECT_THROW(Hfts::build(jug(), o), InvalidArgument);
  ObjectModelOptions few;
  few.num_surface_samples = 5;
  const auto tiny = ObjectModel::fromMesh("tiny", makeBox(Eigen::Vector3d(0.05, 0.05, 0.05)), few);
  EXPECT_THROW(Hfts::build(tiny, {}), InvalidArgument);
}

}  // namespace
