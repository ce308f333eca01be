#include "tipgrasp/perception/object_recognition.hpp"

#include <pcl/features/fpfh.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/registration/sample_consensus_prerejective.h>
#include <pcl/search/kdtree.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <mutex>

#include "detail/free_space.hpp"
#include "detail/point_icp.hpp"
#include "tipgrasp/core/error.hpp"

namespace tipgrasp::perception {

using PointT = pcl::PointNormal;
using CloudT = pcl::PointCloud<PointT>;
using FeatureCloud = pcl::PointCloud<pcl::FPFHSignature33>;

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return 1e3 * std::chrono::duration<double>(Clock::now() - t0).count();
}

CloudT::Ptr toCloud(const Eigen::Matrix3Xd& P, const Eigen::Matrix3Xd& N) {
  CloudT::Ptr c(new CloudT);
  c->resize(static_cast<std::size_t>(P.cols()));
  for (Eigen::Index i = 0; i < P.cols(); ++i) {
    auto& q = (*c)[static_cast<std::size_t>(i)];
    q.getVector3fMap() = P.col(i).cast<float>();
    q.getNormalVector3fMap() = N.col(i).cast<float>();
    q.curvature = 0;
  }
  return c;
}

// Voxel grid on points with normals: PCL averages the normals; renormalize them, drop points without one.
CloudT::Ptr downsample(const CloudT::Ptr& in, double leaf) {
  CloudT::Ptr out(new CloudT);
  pcl::VoxelGrid<PointT> grid;
  grid.setInputCloud(in);
  grid.setLeafSize(static_cast<float>(leaf), static_cast<float>(leaf), static_cast<float>(leaf));
  grid.filter(*out);
  CloudT::Ptr kept(new CloudT);
  for (auto p : *out) {
    const Eigen::Vector3f n = p.getNormalVector3fMap();
    if (!(n.norm() > 0.3f) || !n.allFinite() || !p.getVector3fMap().allFinite()) continue;
    p.getNormalVector3fMap() = n.normalized();
    kept->push_back(p);
  }
  return kept;
}

FeatureCloud::Ptr fpfh(const CloudT::Ptr& cloud, double radius) {
  FeatureCloud::Ptr f(new FeatureCloud);
  pcl::FPFHEstimation<PointT, PointT, pcl::FPFHSignature33> est;
  pcl::search::KdTree<PointT>::Ptr tree(new pcl::search::KdTree<PointT>);
  est.setSearchMethod(tree);
  est.setInputCloud(cloud);
  est.setInputNormals(cloud);
  est.setRadiusSearch(radius);
  est.compute(*f);
  return f;
}

// Points and normals of a PCL cloud as 3 × N float matrices.
struct EigenCloud {
  Eigen::Matrix3Xf points, normals;
  explicit EigenCloud(const CloudT& c)
      : points(3, static_cast<Eigen::Index>(c.size())), normals(points.rows(), points.cols()) {
    for (std::size_t i = 0; i < c.size(); ++i) {
      points.col(static_cast<Eigen::Index>(i)) = c[i].getVector3fMap();
      normals.col(static_cast<Eigen::Index>(i)) = c[i].getNormalVector3fMap();
    }
  }
};

double principalAngle(const Eigen::Matrix2Xd& Q) {
  const Eigen::Vector2d mean = Q.rowwise().mean();  // evaluated once, not per column of the expression
  const Eigen::Matrix2Xd C = Q.colwise() - mean;
  const Eigen::Matrix2d S = C * C.transpose();
  return 0.5 * std::atan2(2 * S(0, 1), S(0, 0) - S(1, 1));
}

// Largest distance between two points, from below within ~15% (two farthest-point sweeps).
double diameter(const Eigen::Matrix3Xd& P) {
  Eigen::Index a = 0;
  const Eigen::Vector3d mean = P.rowwise().mean();
  (P.colwise() - mean).colwise().squaredNorm().maxCoeff(&a);
  return std::sqrt((P.colwise() - P.col(a)).colwise().squaredNorm().maxCoeff());
}

Pose toPose(const Eigen::Matrix4d& T) {
  Pose X = Pose::Identity();
  X.matrix() = T;
  X.linear() = Eigen::Quaterniond(X.rotation()).normalized().toRotationMatrix();
  return X;
}

}  // namespace

struct ObjectLibrary::Data {
  struct Entry {
    std::string name;
    std::shared_ptr<const grasping::ObjectModel> model;
    CloudT::Ptr cloud;  // at voxel_size, for FPFH and global registration
    // FPFH of `cloud`, computed on first need (most views are explained by a resting pose; the features
    // of eight models cost ~2 s to build).
    mutable std::once_flag features_once;
    mutable FeatureCloud::Ptr features;
    const FeatureCloud::Ptr& featuresOf(double radius) const {
      std::call_once(features_once, [&] { features = fpfh(cloud, radius); });
      return features;
    }
    std::unique_ptr<EigenCloud> full, coarse;  // at voxel_size and coarse_voxel_size
    std::unique_ptr<detail::PointKdTree> kd;   // over `full`
    double largest_side = 0, diameter = 0;
    /// Resting on the table on one of the six faces of the model's axes: R maps the model into a table frame
    /// (z up); min_z and height along z; centre, mean radius and principal angle of the footprint (xy).
    struct Rest {
      Eigen::Matrix3d R;
      double min_z, height, radius, principal_angle;
      Eigen::Vector2d centre;
    };
    std::vector<Rest> rests;
  };
  std::vector<std::unique_ptr<Entry>> entries;
  RecognitionOptions options;
};

ObjectLibrary::ObjectLibrary() : data_(std::make_unique<Data>()) {}
ObjectLibrary::~ObjectLibrary() = default;
ObjectLibrary::ObjectLibrary(ObjectLibrary&&) noexcept = default;
ObjectLibrary& ObjectLibrary::operator=(ObjectLibrary&&) noexcept = default;

ObjectLibrary ObjectLibrary::build(const grasping::ObjectCatalog& catalog,
                                   const std::vector<std::string>& names_in,
                                   const RecognitionOptions& options,
                                   const std::vector<UserModel>& user_models) {
  if (!(options.voxel_size > 0) || !(options.coarse_voxel_size > 0) || !(options.feature_radius > 0))
    throw InvalidArgument(describeMismatch("RecognitionOptions", "positive voxel sizes and feature radius",
                                           std::to_string(options.voxel_size) + ", " +
                                               std::to_string(options.coarse_voxel_size) + ", " +
                                               std::to_string(options.feature_radius)));
  std::vector<std::string> names = names_in;
  if (names.empty())
    for (const auto& e : catalog.entries()) names.push_back(e.name);
  for (const auto& u : user_models) names.push_back(u.name);
  for (std::size_t i = 0; i < names.size(); ++i)
    if (std::find(names.begin(), names.begin() + static_cast<std::ptrdiff_t>(i), names[i]) !=
        names.begin() + static_cast<std::ptrdiff_t>(i))
      throw InvalidArgument(
          describeMismatch("ObjectLibrary::build", "each object name once",
                           "'" + names[i] + "' twice (a --model named like a catalog object?)"));
  const std::size_t from_catalog = names.size() - user_models.size();
  ObjectLibrary lib;
  lib.data_->options = options;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto& name = names[i];
    grasping::ObjectModelOptions mo;
    mo.num_surface_samples = 12000;  // ~4 per 4 mm voxel on the largest library object
    auto e = std::make_unique<Data::Entry>();
    e->name = name;
    e->model = std::make_shared<const grasping::ObjectModel>(
        i < from_catalog ? catalog.loadObject(name, mo) : loadUserModel(user_models[i - from_catalog], mo));
    const Eigen::Matrix3Xd& S = e->model->surfacePoints();
    e->cloud = downsample(toCloud(S, e->model->surfaceNormals()), options.voxel_size);
    e->full = std::make_unique<EigenCloud>(*e->cloud);
    e->coarse = std::make_unique<EigenCloud>(*downsample(e->cloud, options.coarse_voxel_size));
    e->kd = std::make_unique<detail::PointKdTree>(e->full->points);
    e->largest_side = e->model->size().maxCoeff();
    // The mean is evaluated first: inside the expression Eigen recomputes it for every column (O(n^2)).
    const Eigen::Vector3d mean = S.rowwise().mean();
    e->diameter = 2 * (S.colwise() - mean).colwise().norm().maxCoeff();
    for (int axis = 0; axis < 3; ++axis)
      for (double sign : {1.0, -1.0}) {
        Data::Entry::Rest r;
        r.R = Eigen::Quaterniond::FromTwoVectors(sign * Eigen::Vector3d::Unit(axis), Eigen::Vector3d::UnitZ())
                  .toRotationMatrix();
        const Eigen::Matrix3Xd Q = r.R * S;
        r.min_z = Q.row(2).minCoeff();
        r.height = Q.row(2).maxCoeff() - r.min_z;
        r.centre = Q.topRows<2>().rowwise().mean();
        r.radius = (Q.topRows<2>().colwise() - r.centre).colwise().norm().mean();
        r.principal_angle = principalAngle(Q.topRows<2>());
        e->rests.push_back(r);
      }
    lib.data_->entries.push_back(std::move(e));
  }
  return lib;
}

std::vector<std::string> ObjectLibrary::names() const {
  std::vector<std::string> n;
  for (const auto& e : data_->entries) n.push_back(e->name);
  return n;
}
std::size_t ObjectLibrary::size() const {
  return data_->entries.size();
}
const RecognitionOptions& ObjectLibrary::options() const {
  return data_->options;
}

const grasping::ObjectModel& ObjectLibrary::model(const std::string& name) const {
  for (const auto& e : data_->entries)
    if (e->name == name) return *e->model;
  std::string all;
  for (const auto& e : data_->entries) all += (all.empty() ? "" : ", ") + e->name;
  throw InvalidArgument(describeMismatch("ObjectLibrary::model", "one of: " + all, "'" + name + "'"));
}

namespace {

struct Score {
  double fitness = 0, rmse = 0, coverage = 0;
  double value() const { return fitness * coverage; }
};

// fitness: share of the cluster's points within `dist` of the model under X_CO (and their RMS distance);
// coverage: share of the model's points facing the camera (n·view > 0.3) with a cluster point within 2 dist
// (over an even stride of at most max_model_points of them).
Score score(const Eigen::Matrix3Xf& cluster_C, const detail::PointKdTree& cluster_kd,
            const EigenCloud& model_O, const detail::PointKdTree& model_kd, const Pose& X_CO, double dist,
            Eigen::Index max_model_points = std::numeric_limits<Eigen::Index>::max()) {
  Score s;
  const Eigen::Isometry3f X_OC = X_CO.inverse().cast<float>(), X_COf = X_CO.cast<float>();
  const float d2max = static_cast<float>(dist * dist);
  double sum2 = 0;
  int inl = 0;
  for (Eigen::Index i = 0; i < cluster_C.cols(); ++i) {
    float d2 = 0;
    model_kd.nearest(X_OC * Eigen::Vector3f(cluster_C.col(i)), d2);
    if (d2 <= d2max) {
      ++inl;
      sum2 += d2;
    }
  }
  s.fitness = cluster_C.cols() ? static_cast<double>(inl) / static_cast<double>(cluster_C.cols()) : 0.0;
  s.rmse = inl > 0 ? std::sqrt(sum2 / inl) : 0.0;
  int facing = 0, covered = 0;
  const Eigen::Index n_model = model_O.points.cols();
  const Eigen::Index step = max_model_points < 1 || max_model_points >= n_model
                                ? 1
                                : (n_model + max_model_points - 1) / max_model_points;
  for (Eigen::Index i = 0; i < model_O.points.cols(); i += step) {
    const Eigen::Vector3f p_C = X_COf * Eigen::Vector3f(model_O.points.col(i));
    const Eigen::Vector3f n_C = X_COf.linear() * model_O.normals.col(i);
    if (n_C.dot(-p_C.normalized()) < 0.3f) continue;
    ++facing;
    float d2 = 0;
    cluster_kd.nearest(p_C, d2);
    if (d2 <= 4 * d2max) ++covered;
  }
  s.coverage = facing > 0 ? static_cast<double>(covered) / facing : 0.0;
  return s;
}

// The cluster under the table frame T: origin below its centroid, z up along the table normal.
struct TableView {
  Pose X_CT = Pose::Identity();
  /// The cluster's height above the table (98% quantile, m), its footprint's principal angle in T (rad), and
  /// the viewing direction in T's plane.
  double height = 0, principal_angle = 0;
  Eigen::Vector2d view_dir_T = Eigen::Vector2d::UnitX();
};

TableView tableView(const Eigen::Matrix3Xd& P, const TablePlane& table) {
  TableView v;
  const Eigen::Vector3d centroid = P.rowwise().mean();
  const Eigen::Vector3d n = table.normal, e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  v.X_CT.linear().col(0) = e1;
  v.X_CT.linear().col(1) = e2;
  v.X_CT.linear().col(2) = n;
  v.X_CT.translation() = centroid - table.distance(centroid) * n;
  const Eigen::Matrix3Xd P_T = v.X_CT.inverse() * P;
  std::vector<double> h(P_T.cols());
  for (Eigen::Index i = 0; i < P_T.cols(); ++i) h[static_cast<std::size_t>(i)] = P_T(2, i);
  std::sort(h.begin(), h.end());
  v.height = h[static_cast<std::size_t>(0.98 * static_cast<double>(h.size() - 1))];
  v.principal_angle = principalAngle(P_T.topRows<2>());
  const Eigen::Vector3d view_T = v.X_CT.linear().transpose() * centroid.normalized();
  if (view_T.head<2>().norm() > 1e-6) v.view_dir_T = view_T.head<2>().normalized();
  return v;
}

// At most n of the columns of P, an even stride over them.
Eigen::Matrix3Xf strided(const Eigen::Matrix3Xf& P, int n) {
  const Eigen::Index keep = std::min<Eigen::Index>(P.cols(), std::max(n, 3));
  Eigen::Matrix3Xf out(3, keep);
  for (Eigen::Index k = 0; k < keep; ++k) out.col(k) = P.col(k * P.cols() / keep);
  return out;
}

// The share of (an even stride of at most 400 of) the model's points (object frame) in view under X_CO and
// facing the camera (n·view ≥ 0.3: a face seen edge-on images as a sliver a pose a millimetre off misses)
// that the sensor saw through.
template <typename Matrix>
double seenThroughShare(const detail::FreeSpace& free_space, const Matrix& P_O, const Matrix& N_O,
                        const Pose& X_CO, const RecognitionOptions& o) {
  const Eigen::Index step = std::max<Eigen::Index>(1, (P_O.cols() + 399) / 400);
  int in_view = 0, seen = 0;
  for (Eigen::Index i = 0; i < P_O.cols(); i += step) {
    const Eigen::Vector3d p_C = X_CO * P_O.col(i).template cast<double>();
    const Eigen::Vector3d n_C = X_CO.linear() * N_O.col(i).template cast<double>();
    if (n_C.dot(-p_C.normalized()) < 0.3 || !free_space.inView(p_C)) continue;
    ++in_view;
    seen += free_space.seenThrough(p_C, o.seen_through_distance, o.seen_through_pixels);
  }
  return in_view > 0 ? static_cast<double>(seen) / in_view : 0.0;
}

// recognize()'s steps over one cluster: pose hypotheses per library entry, ranked on coarse clouds (against
// the full-resolution other side, so distances stay exact), the best few refined at full resolution.
class RecognitionSearch {
 public:
  using Entry = ObjectLibrary::Data::Entry;
  struct Hypothesis {
    const Entry* e;
    Eigen::Matrix4d T_OC;
    Score s;
  };

  RecognitionSearch(CloudT::Ptr cl, const ObjectLibrary& library, const Frame* frame)
      : o_(library.options()),
        cl_(std::move(cl)),
        full_(*cl_),
        coarse_(*downsample(cl_, o_.coarse_voxel_size)),
        coarse_subset_(strided(coarse_.points, o_.hypothesis_points)),
        full_subset_(strided(full_.points, o_.refine_points)),
        cl_kd_(full_.points),
        debug_(std::getenv("TIPGRASP_DEBUG_RECOGNITION") != nullptr) {
    if (frame)
      if (const auto k = detail::intrinsicsOf(*frame)) free_space_.emplace(*frame, *k);
  }

  // Size gate: a view never spans more than the object, and shows a fair part of it.
  std::vector<const Entry*> candidates(const ObjectLibrary& library) const {
    const double cluster_diameter = diameter(full_.points.cast<double>());
    std::vector<const Entry*> out;
    for (const auto& e : library.data().entries)
      if (cluster_diameter <= e->diameter + o_.size_slack &&
          cluster_diameter >= o_.min_extent_share * e->largest_side)
        out.push_back(e.get());
    return out;
  }

  // 1. Resting on the table: each face-down orientation whose height matches the cluster's, 8 yaws around
  //    the principal direction of the footprint, the centre behind the visible side; a coarse ICP each.
  void restingHypotheses(const std::vector<const Entry*>& candidates, const TableView& v) {
    const auto phase = Clock::now();
    for (const Entry* e : candidates)
      for (const auto& rest : e->rests) {
        if (v.height > rest.height + o_.size_slack || v.height < 0.6 * rest.height) continue;
        for (int k = 0; k < 8; ++k) {
          const double yaw = v.principal_angle - rest.principal_angle + k * M_PI / 4;
          const Eigen::Matrix3d R_yaw = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
          Pose X_TO = Pose::Identity();
          X_TO.linear() = R_yaw * rest.R;
          const Eigen::Vector2d c =
              0.5 * rest.radius * v.view_dir_T - R_yaw.topLeftCorner<2, 2>() * rest.centre;
          X_TO.translation() = Eigen::Vector3d(c.x(), c.y(), -rest.min_z);
          const Eigen::Matrix4d T_OC = (v.X_CT * X_TO).inverse().matrix();
          consider(*e,
                   detail::icpPointToPoint(coarse_subset_, *e->kd, T_OC, 3 * o_.icp_distance,
                                           o_.coarse_icp_iterations, o_.icp_tolerance),
                   "rest");
        }
      }
    if (debug_) std::fprintf(stderr, "resting hypotheses: %zu in %.1f ms\n", hyps_.size(), msSince(phase));
  }

  // 2. Global registration on FPFH features (PCL), seeded.
  void featureHypotheses(const std::vector<const Entry*>& candidates) {
    const auto phase = Clock::now();
    FeatureCloud::Ptr cf = fpfh(cl_, o_.feature_radius);
    Rng rng(o_.seed);
    CloudT aligned;
    for (const Entry* e : candidates)
      for (int attempt = 0; attempt < o_.attempts; ++attempt) {
        pcl::SampleConsensusPrerejective<PointT, PointT, pcl::FPFHSignature33> align;
        align.setInputSource(cl_);
        align.setSourceFeatures(cf);
        align.setInputTarget(e->cloud);
        align.setTargetFeatures(e->featuresOf(o_.feature_radius));
        align.setMaximumIterations(o_.ransac_iterations);
        align.setNumberOfSamples(o_.samples);
        align.setCorrespondenceRandomness(o_.correspondence_randomness);
        align.setSimilarityThreshold(static_cast<float>(o_.similarity));
        align.setMaxCorrespondenceDistance(o_.inlier_distance);
        align.setInlierFraction(static_cast<float>(o_.inlier_fraction));
        // PCL draws samples with std::rand: seed it from ours so the same seed gives the same poses.
        std::srand(static_cast<unsigned>(rng.nextSeed() & 0x7fffffff));
        align.align(aligned);
        if (!align.hasConverged() || !align.getFinalTransformation().allFinite()) continue;
        const Eigen::Matrix4d T = align.getFinalTransformation().cast<double>();
        consider(*e,
                 detail::icpPointToPoint(coarse_subset_, *e->kd, T, 2 * o_.icp_distance,
                                         o_.coarse_icp_iterations, o_.icp_tolerance),
                 "fpfh");
        if (good(hyps_.back())) break;
      }
    if (debug_) std::fprintf(stderr, "FPFH hypotheses done in %.1f ms\n", msSince(phase));
  }

  // 3. Refine the best few by two-stage ICP at full resolution; keep the best into `best`. Hypotheses that
  //    pass the acceptance thresholds rank above those that do not, then by fitness × coverage (a partly
  //    hidden ball must not lose to a look-alike that fits its points but covers too little).
  //    Hypotheses refined are used up: a later call refines those added since, keeping the best over all.
  void refineBest(Recognition& best) {
    std::sort(hyps_.begin(), hyps_.end(),
              [](const Hypothesis& a, const Hypothesis& b) { return a.s.value() > b.s.value(); });
    if (hyps_.size() > static_cast<std::size_t>(o_.refined_hypotheses))
      hyps_.resize(static_cast<std::size_t>(o_.refined_hypotheses));
    for (const auto& h : hyps_) {
      Eigen::Matrix4d T_OC = h.T_OC;
      for (double dist : {2 * o_.icp_distance, o_.icp_distance})
        T_OC =
            detail::icpPointToPoint(full_subset_, *h.e->kd, T_OC, dist, o_.icp_iterations, o_.icp_tolerance);
      const Pose X_CO = toPose(T_OC).inverse();
      Recognition r;
      r.best_candidate = h.e->name;
      r.X_CO = X_CO;
      const Score s = score(full_.points, cl_kd_, *h.e->full, *h.e->kd, X_CO, o_.fitness_distance);
      r.fitness = s.fitness;
      r.rmse = s.rmse;
      r.coverage = s.coverage;
      r.seen_through = seenThrough(*h.e, X_CO);
      if (debug_)
        std::fprintf(stderr, "%s refined fit %.3f cov %.3f rmse %.4f seen through %.3f\n", h.e->name.c_str(),
                     r.fitness, r.coverage, r.rmse, r.seen_through);
      const double value = s.value() + (acceptable(r) ? 1.0 : 0.0);
      if (value > best_value_) {
        best_value_ = value;
        r.candidates_tried = best.candidates_tried;
        best = r;
      }
    }
    hyps_.clear();
  }

  Eigen::Matrix3Xd points() const { return full_.points.cast<double>(); }

  // Whether a refined pose may name the cluster: it explains the points, covers the model's visible side,
  // and the sensor did not see through the model's surface.
  bool acceptable(const Recognition& r) const {
    return !r.best_candidate.empty() && r.fitness >= o_.min_fitness && r.coverage >= o_.min_coverage &&
           r.seen_through <= o_.max_seen_through;
  }

 private:
  void consider(const Entry& e, const Eigen::Matrix4d& T_OC, const char* how) {
    if (!T_OC.allFinite()) return;
    const Score s = score(coarse_subset_, cl_kd_, *e.coarse, *e.kd, toPose(T_OC).inverse(),
                          o_.fitness_distance, o_.hypothesis_points);
    if (debug_) std::fprintf(stderr, "%s %s fit %.3f cov %.3f\n", e.name.c_str(), how, s.fitness, s.coverage);
    hyps_.push_back({&e, T_OC, s});
  }
  double seenThrough(const Entry& e, const Pose& X_CO) const {
    return free_space_ ? seenThroughShare(*free_space_, e.full->points, e.full->normals, X_CO, o_) : 0.0;
  }
  bool good(const Hypothesis& h) const {
    return h.s.fitness >= o_.good_fitness && h.s.coverage >= o_.good_coverage;
  }

  const RecognitionOptions& o_;
  CloudT::Ptr cl_;
  const EigenCloud full_, coarse_;
  const Eigen::Matrix3Xf coarse_subset_, full_subset_;
  const detail::PointKdTree cl_kd_;
  const bool debug_;
  std::optional<detail::FreeSpace> free_space_;
  std::vector<Hypothesis> hyps_;
  double best_value_ = -1;  // refineBest's best so far: fitness × coverage, + 1 if acceptable
};

}  // namespace

Recognition recognize(const Cluster& cluster, const ObjectLibrary& library,
                      const std::optional<TablePlane>& table, const Frame* frame) {
  const auto t0 = Clock::now();
  const auto& o = library.options();
  Recognition best;
  if (cluster.points_C.cols() < 10 || cluster.normals_C.cols() != cluster.points_C.cols()) return best;
  CloudT::Ptr cl = downsample(toCloud(cluster.points_C, cluster.normals_C), o.voxel_size);
  if (cl->size() < 10) return best;
  RecognitionSearch search(cl, library, frame);
  const auto candidates = search.candidates(library);
  best.candidates_tried = static_cast<int>(candidates.size());
  if (candidates.empty()) {  // no library object has this size: unknown, without computing features
    best.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
    return best;
  }
  if (table) {
    search.restingHypotheses(candidates, tableView(search.points(), *table));
    search.refineBest(best);
  }
  // Global registration unless a resting pose is acceptable or explains the cluster's points (its coverage
  // may be low: an object partly hidden by another, which global registration would not cover better).
  if (!search.acceptable(best) && (best.best_candidate.empty() || best.fitness < o.good_fitness)) {
    search.featureHypotheses(candidates);
    search.refineBest(best);
  }
  if (search.acceptable(best)) {
    best.id = best.best_candidate;
  } else {
    best.id = "unknown";
    best.X_CO = Pose::Identity();
  }
  best.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return best;
}

double seenThroughShare(const Frame& frame, const grasping::ObjectModel& model, const Pose& X_CO,
                        const RecognitionOptions& options) {
  const auto k = detail::intrinsicsOf(frame);
  if (!k) return 0.0;
  const detail::FreeSpace free_space(frame, *k);
  return seenThroughShare(free_space, model.surfacePoints(), model.surfaceNormals(), X_CO, options);
}

double addS(const Eigen::Matrix3Xd& model_points, const Pose& X_true, const Pose& X_est) {
  if (model_points.cols() == 0) throw InvalidArgument(describeMismatch("addS", "model points", "none"));
  const detail::PointKdTree est(
      ((X_est.linear() * model_points).colwise() + X_est.translation()).cast<float>());
  double sum = 0;
  for (Eigen::Index i = 0; i < model_points.cols(); ++i) {
    float d2 = 0;
    est.nearest((X_true * Eigen::Vector3d(model_points.col(i))).cast<float>(), d2);
    sum += std::sqrt(static_cast<double>(d2));
  }
  return sum / static_cast<double>(model_points.cols());
}

}  // namespace tipgrasp::perception
