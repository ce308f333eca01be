// ForestHeuristic's stored form (the memory's "forest" and "rstar" models): serialize, and deserialize with
// the checks that refuse another hand's, corrupt or forged bytes.
#include <cstring>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/detail/binary_io.hpp"
#include "tipgrasp/learning/forest_heuristic.hpp"

namespace tipgrasp::learning {
namespace {

using grasping::detail::BinaryReader;
using grasping::detail::BinaryWriter;
constexpr char kMagic[8] = {'T', 'G', 'H', 'E', 'U', 'R', '0', '2'};
// Version 01: no experience density after the forest.
constexpr char kMagicV1[8] = {'T', 'G', 'H', 'E', 'U', 'R', '0', '1'};

}  // namespace

std::vector<char> ForestHeuristic::serialize() const {
  BinaryWriter w;
  w.putBytes(kMagic, sizeof(kMagic));
  w.put(hand_hash_);
  w.put(static_cast<std::int32_t>(kind_ == Kind::R ? 0 : 1));
  w.put(static_cast<std::int32_t>(lower_.size()));
  w.putBytes(lower_.data(), sizeof(double) * static_cast<std::size_t>(lower_.size()));
  w.putBytes(upper_.data(), sizeof(double) * static_cast<std::size_t>(upper_.size()));
  w.put(code_position_weight_);
  w.put(centroid_distance_weight_);
  w.put(reference_log_density_);
  w.put(coverage_threshold_);
  const auto f = forest_->serialize();
  w.put(static_cast<std::uint64_t>(f.size()));
  w.putBytes(f.data(), f.size());
  const std::string density = density_ ? density_->toJson().dump() : std::string();
  w.put(static_cast<std::uint64_t>(density.size()));
  w.putBytes(density.data(), density.size());
  return w.finish();
}

std::shared_ptr<const ForestHeuristic> ForestHeuristic::deserialize(const kinematics::HandModel& hand,
                                                                    std::vector<char> bytes) {
  BinaryReader rd(std::move(bytes));
  auto fail = [](const std::string& what) {
    return InvalidArgument(
        describeMismatch("learned heuristic data", "a tipgrasp heuristic blob (TGHEUR02 or 01)", what));
  };
  if (!rd.ok()) throw fail("a checksum mismatch (corrupt or truncated)");
  char magic[8];
  if (!rd.getBytes(magic, 8)) throw fail("another format");
  const bool v1 = std::memcmp(magic, kMagicV1, 8) == 0;
  if (!v1 && std::memcmp(magic, kMagic, 8) != 0) throw fail("another format");
  std::shared_ptr<ForestHeuristic> h(new ForestHeuristic());
  std::int32_t kind = 0, d = 0;
  if (!rd.get(h->hand_hash_) || !rd.get(kind) || !rd.get(d)) throw fail("a short header");
  if (h->hand_hash_ != hand.contentHash() || d != hand.numActuated())
    throw InvalidArgument(describeMismatch("learned heuristic", "one trained for hand '" + hand.name() + "'",
                                           "one trained for another hand model (content hash differs)"));
  h->kind_ = kind == 0 ? Kind::R : Kind::RStar;
  h->lower_.resize(d);
  h->upper_.resize(d);
  std::uint64_t fsize = 0;
  if (!rd.getBytes(h->lower_.data(), sizeof(double) * static_cast<std::size_t>(d)) ||
      !rd.getBytes(h->upper_.data(), sizeof(double) * static_cast<std::size_t>(d)) ||
      !rd.get(h->code_position_weight_) || !rd.get(h->centroid_distance_weight_) ||
      !rd.get(h->reference_log_density_) || !rd.get(h->coverage_threshold_) || !rd.get(fsize))
    throw fail("a short header");
  if (fsize > rd.remaining()) throw fail("a truncated forest");  // before allocating what the count says
  std::vector<char> f(fsize);
  if (!rd.getBytes(f.data(), f.size())) throw fail("a truncated forest");
  h->forest_ = RegressionForest::deserialize(std::move(f));
  if (!v1) {
    std::uint64_t dsize = 0;
    if (!rd.get(dsize) || dsize > rd.remaining()) throw fail("a truncated experience density");
    std::string density(dsize, '\0');
    if (!rd.getBytes(density.data(), density.size())) throw fail("a truncated experience density");
    if (dsize > 0) {
      try {
        h->density_ = GaussianMixture::fromJson(Json::parse(density));
      } catch (const std::exception& e) {
        throw fail(std::string("an unreadable experience density (") + e.what() + ")");
      }
      if (h->density_->dimension() != h->forest_->inputDimension())
        throw fail("an experience density of another dimension");
    }
  }
  if (!rd.atEnd()) throw fail("trailing bytes");
  const int f_tips = hand.numFingertips();
  const int want = f_tips * (f_tips - 1) + (h->kind_ == Kind::RStar ? 1 : 0);
  if (h->forest_->inputDimension() != want || h->forest_->outputDimension() != d)
    throw fail("a forest of other dimensions");
  return h;
}

}  // namespace tipgrasp::learning
