#pragma once
// One plan's search over an object's HFTS: the workspace of GraspPlanner::plan. Its steps carry the paper's
// names (Sec. III-A and [14]): evaluate a contact tuple (Γ = Q + αR, or R alone), climb one HFTS level by
// stochastic hill climbing, rank the leaf candidates, assign the fingertips, screen the pad normals, and
// realize a hand (code match, post-optimization, validation). Restarts repeat the climb from the top level
// until a hand is valid or a limit is reached.
#include <Eigen/Core>
#include <chrono>
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include "tipgrasp/grasping/planner.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"

namespace tipgrasp::grasping::detail {

using Wrench = Eigen::Matrix<double, 6, 1>;

/// Unit facet normals of earlier Q1 evaluations, the oldest overwritten first: each gives an exact upper
/// bound max_i u·w_i on the Q1 of any wrench set W.
class BoundDirections {
 public:
  explicit BoundDirections(int capacity);
  void add(const Wrench& u);
  /// min over the pool of max_i u·w_i (∞ for an empty pool); `best` receives the minimizing u.
  double bound(const Eigen::Matrix<double, 6, Eigen::Dynamic>& W, Wrench& best);

 private:
  Eigen::Matrix<double, 6, Eigen::Dynamic> U_;
  Eigen::Index next_ = 0, size_ = 0;
  Eigen::MatrixXd projections_;
};

/// Γ of one tuple of HFTS nodes and what the search keeps of it.
struct TupleEvaluation {
  double gamma = -std::numeric_limits<double>::infinity();
  double q1 = 0, reach = 0;
  /// Γ's penalty for contacts on inferred surface (SearchOptions::inferred_contact_penalty), Γ's units.
  double inferred_penalty = 0;
  /// Θ_γ, the heuristic's configuration for the tuple (empty when the heuristic was not asked).
  Eigen::VectorXd q;
  /// gamma is only an upper bound (Q1 not computed): it could not beat the incumbent.
  bool pruned = false;
  /// Passed the pad-normal screen (a tuple that failed it has gamma −∞).
  bool screened = false;
  /// The weakest facet directions of its wrench hull (Q1 evaluated).
  std::vector<Wrench> weakest;
};

/// A tuple and its evaluation, keyed by the tuple's hash.
using TupleTable = std::unordered_map<std::uint64_t, std::pair<std::vector<int>, TupleEvaluation>>;

class HftsSearch {
 public:
  /// `options` has its torque scales already set; all references outlive the search.
  HftsSearch(const kinematics::HandModel& hand, const ReachabilityHeuristic& heuristic,
             const GraspValidator& validator, const ObjectModel& object, const Hfts& hfts,
             const PlannerOptions& options, Rng& rng, RestartMemory* memory);

  /// Restarts until a hand is valid or a limit is reached; fills everything in `result` but its time.
  void run(PlanResult& result);

 private:
  struct Restart {
    bool abandoned = false;
    std::vector<int> top_tuple;  ///< after the level-0 climb
    TupleEvaluation best;
    TupleTable leaves;  ///< every tuple the leaf level's climb evaluated
  };
  enum class Outcome { Searching, Found, Stop };

  // The restart loop's steps.
  Outcome checkLimits(PlanResult& result) const;
  Outcome searchOnce(PlanResult& result);
  Outcome countRestartBelowMinGamma(PlanResult& result);
  std::vector<int> startTuple();
  Restart climbAllLevels(std::vector<int> tuple);
  void climbLevel(int level, std::vector<int>& tuple, TupleEvaluation& best, TupleTable& seen);
  std::vector<int> propose(const std::vector<int>& tuple, bool& moved);
  bool hopeless(const TupleEvaluation& e) const;

  // Evaluating tuples.
  Contact contactAt(int node, bool leaf) const;
  double inferredPenalty(const std::vector<int>& tuple, bool leaf) const;
  ReachabilityEstimate reachabilityOfContacts();
  TupleEvaluation evaluateContactTuple(const std::vector<int>& tuple, bool leaf, double threshold,
                                       const std::vector<Wrench>& incumbent_weakest);
  void evaluateQuality(TupleEvaluation& e, double threshold, const std::vector<Wrench>& incumbent_weakest);
  TupleEvaluation evaluateRemembered(const std::vector<int>& tuple, bool leaf, double threshold,
                                     const std::vector<Wrench>& incumbent_weakest);
  bool passesScreen(const std::vector<int>& tuple, bool leaf, TupleEvaluation& e);
  void assignFingertips(std::vector<int>& tuple, TupleEvaluation& e, bool leaf);

  // From leaf candidates to a grasp.
  std::vector<std::uint64_t> rankLeafCandidates(TupleTable& leaves);
  bool realizeHand(const std::vector<int>& leaves, const TupleEvaluation& e, PlanResult& result);
  bool armReaches(const Pose& X_OH);
  bool armExecutes(const Eigen::VectorXd& q, const Pose& X_OH, PlanResult& result);
  std::pair<Pose, double> closedFormPose(const Eigen::VectorXd& q, kinematics::HandData& data) const;

  bool timeLeft() const;

  const kinematics::HandModel& hand_;
  const ReachabilityHeuristic& heuristic_;
  const GraspValidator& validator_;
  const ObjectModel& object_;
  const Hfts& hfts_;
  const PlannerOptions& o_;
  Rng& rng_;
  RestartMemory* memory_;
  const int f_;
  const bool quality_;  ///< Γ includes Q1
  const GraspCodeOptions code_options_;
  const std::optional<SolidHalfSpace> table_;
  const double min_pad_cos_;
  const std::chrono::steady_clock::time_point t0_;
  PlanStatistics* st_ = nullptr;
  std::vector<Contact> contacts_;  ///< the fingertips' contacts of the tuple at hand
  BoundDirections pool_;
  /// Fully evaluated tuples of the whole plan (restarts revisit the same upper-level tuples; node indices are
  /// unique across levels, so a tuple's key names its level too).
  std::unordered_map<std::uint64_t, TupleEvaluation> memo_;
  kinematics::HandData screen_data_;
  /// Per HFTS node, the share of its samples shape completion inferred (empty: none, or no penalty).
  std::vector<double> node_inferred_share_;
};

}  // namespace tipgrasp::grasping::detail
