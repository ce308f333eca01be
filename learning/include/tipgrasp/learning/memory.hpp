#pragma once
/// The system's memory M (paper Fig. 3): one SQLite database holding the grasping manifold M_M, the
/// experiences M_E (not yet dreamt on) and M*_E (every successful experience), every generation's parameters
/// and figures, per-generation evaluations, and the trained models.
///
/// Durability: experiences are committed one by one as they are made; a generation (its manifold, models,
/// figures, and the consumption of M_E) is one transaction. Killing the process at any moment leaves the last
/// committed generation whole and loses no committed experience. A database made for another hand model, or
/// one that is corrupt or of another schema, is refused with a FileError that says so. A schema-1 memory
/// (before experiences kept their contacts) is upgraded in place to schema 2 when opened; its experiences
/// keep no contacts.
///
/// Storage: the latest generation's full M_M, and a seeded subsample of every generation's M_M (for plots);
/// the latest models. Not thread-safe: one Memory per thread (SQLite serializes writers across processes).

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/core/types.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"

namespace tipgrasp::learning {

/// One successful grasp: the post-optimized configuration Θ_E, r (object centre of mass to the contacts'
/// centroid) and the grasp γ itself, whose code C(γ) is R*'s input (Eq. 12).
struct Experience {
  std::int64_t id = 0;  ///< assigned by the memory
  std::string object;
  Eigen::VectorXd q;             ///< rad, the hand's actuated joints
  double centroid_distance = 0;  ///< r, metres
  /// γ: the planned contacts (object frame, m; outward surface normals), one per fingertip; empty for
  /// experiences stored before the memory kept them (schema 1), whose code is then C(F(Θ_E)).
  std::vector<Contact> contacts;
  double q1 = 0;       ///< validation Q1 at the achieved contacts
  double epsilon = 0;  ///< metres
  int generation = 0;  ///< the generation whose heuristic planned it
  /// How its execution went (robot_io's ExecutionOutcome name, "succeeded" for a grasp that put the object
  /// in the bin in physics or on the robot); empty for a grasp that was planned only.
  std::string outcome;
};

/// One generation's record (Algorithm 1's figures).
struct GenerationRecord {
  int generation = 0;
  /// |S_n|: new samples drawn around the experiences (0 for the bootstrap).
  std::size_t new_samples = 0;
  /// m of the BIC-selected GMM (0 for the bootstrap) and its BIC.
  int components = 0;
  double bic = 0;
  /// Experiences consumed (|M_E|).
  std::size_t experiences = 0;
  /// Seconds per stage, e.g. {"gmm": .., "sampling": .., "resampling": .., "forest": ..}.
  Json durations = Json::object();
  /// The parameters that produced it (N_i, m̂, β, ρ, σ, forest options, seeds).
  Json parameters = Json::object();
  /// Anything else (BIC per m, samples per experience).
  Json figures = Json::object();
};

/// One evaluation of a heuristic on an object at a generation.
/// One evaluation of a heuristic on an object. The ε and Q1 statistics are over the grasps found: NaN when
/// none was (success_rate 0); the time statistics are over all plans: NaN when there were none (grasps 0).
struct EvaluationRecord {
  int generation = 0;
  std::string object, heuristic;
  int grasps = 0;
  double success_rate = 0;
  double mean_epsilon_cm = 0, std_epsilon_cm = 0;  ///< cm
  double mean_q1 = 0, std_q1 = 0;
  double mean_time_s = 0, std_time_s = 0;
  Json extra = Json::object();
};

class Memory {
 public:
  /// Opens or creates the database for `hand`. Throws FileError if it cannot be opened, is not a tipgrasp
  /// memory, fails SQLite's integrity check, or was made for another hand (content hash).
  static std::unique_ptr<Memory> open(const std::filesystem::path& file, const kinematics::HandModel& hand);
  ~Memory();
  Memory(const Memory&) = delete;
  Memory& operator=(const Memory&) = delete;

  const std::filesystem::path& path() const { return path_; }
  /// The newest committed generation, or nullopt for a fresh memory.
  std::optional<int> latestGeneration() const;
  /// M_M of the newest generation (d × N_i); throws FileError if there is none.
  Eigen::MatrixXd manifold() const;
  /// The stored subsample of generation g's M_M (d × n).
  Eigen::MatrixXd manifoldHistory(int generation) const;
  std::vector<GenerationRecord> generations() const;

  /// Adds a successful experience to M_E and M*_E (its own transaction). Throws InvalidArgument for a wrong
  /// dimension, non-finite values, or contacts that are neither none nor one per fingertip with unit normals.
  std::int64_t addExperience(const Experience& e);
  /// M_E: experiences not yet consumed by a generation.
  std::vector<Experience> pendingExperiences() const;
  /// M*_E: every experience ever stored.
  std::vector<Experience> allExperiences() const;

  /// Atomically: the generation's record, its M_M (full; a `history_samples` subsample kept for good), its
  /// models (kind → bytes, replacing older ones of that kind), and M_E ← ∅ for the listed experience ids.
  void commitGeneration(const GenerationRecord& record, const Eigen::MatrixXd& manifold,
                        const std::vector<std::pair<std::string, std::vector<char>>>& models,
                        const std::vector<std::int64_t>& consumed_experiences,
                        std::size_t history_samples = 2000);
  /// The newest model of a kind ("forest", "rstar", "gmm"), or nullopt; with the generation it belongs to.
  std::optional<std::pair<int, std::vector<char>>> model(const std::string& kind) const;
  /// Stores (or replaces) models outside a generation (e.g. R* trained after the evolution).
  void putModel(const std::string& kind, int generation, const std::vector<char>& bytes);

  /// Stores (or replaces) an evaluation. Statistics may be NaN only where EvaluationRecord says they are
  /// undefined (they are read back as NaN); any other non-finite figure throws InvalidArgument.
  void addEvaluation(const EvaluationRecord& e);
  std::vector<EvaluationRecord> evaluations() const;

  struct Db;  ///< the SQLite connection (opaque)

 private:
  Memory() = default;
  std::filesystem::path path_;
  int dof_ = 0, fingertips_ = 0;
  std::unique_ptr<Db> db_;
};

}  // namespace tipgrasp::learning
