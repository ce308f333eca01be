#include "tipgrasp/kinematics/fcl_geometry.hpp"

#include <vector>

namespace tipgrasp::kinematics {

namespace {

using ObbModel = fcl::BVHModel<fcl::OBBd>;
using FclFitter = fcl::detail::BVFitterBase<fcl::OBBd>;
using FclSplitter = fcl::detail::BVSplitterBase<fcl::OBBd>;

// FCL's own fitter, keeping every box it fits.
class RecordingFitter final : public FclFitter {
 public:
  explicit RecordingFitter(std::vector<fcl::OBBd>& boxes) : boxes_(boxes) {}
  void set(fcl::Vector3d* v, fcl::Triangle* t, fcl::BVHModelType type) override { fitter_.set(v, t, type); }
  void set(fcl::Vector3d* v, fcl::Vector3d* prev, fcl::Triangle* t, fcl::BVHModelType type) override {
    fitter_.set(v, prev, t, type);
  }
  fcl::OBBd fit(unsigned int* primitives, int n) override {
    return boxes_.emplace_back(fitter_.fit(primitives, n));
  }
  void clear() override { fitter_.clear(); }

 private:
  fcl::detail::BVFitter<fcl::OBBd> fitter_;
  std::vector<fcl::OBBd>& boxes_;
};

// FCL's default splitter (split at the mean along the box's longest axis), keeping every answer.
class RecordingSplitter final : public FclSplitter {
 public:
  explicit RecordingSplitter(std::vector<std::uint8_t>& sides) : sides_(sides) {}
  void set(fcl::Vector3d* v, fcl::Triangle* t, fcl::BVHModelType type) override { splitter_.set(v, t, type); }
  void computeRule(const fcl::OBBd& bv, unsigned int* primitives, int n) override {
    splitter_.computeRule(bv, primitives, n);
  }
  bool apply(const fcl::Vector3d& q) const override {
    const bool right = splitter_.apply(q);
    sides_.push_back(right ? 1 : 0);
    return right;
  }
  void clear() override { splitter_.clear(); }

 private:
  fcl::detail::BVSplitter<fcl::OBBd> splitter_{fcl::detail::SPLIT_METHOD_MEAN};
  std::vector<std::uint8_t>& sides_;
};

// Hands out a record's boxes in order; `overrun` is set if the build asks for more than it holds.
class ReplayFitter final : public FclFitter {
 public:
  explicit ReplayFitter(const std::vector<fcl::OBBd>& boxes) : boxes_(boxes) {}
  void set(fcl::Vector3d*, fcl::Triangle*, fcl::BVHModelType) override {}
  void set(fcl::Vector3d*, fcl::Vector3d*, fcl::Triangle*, fcl::BVHModelType) override {}
  fcl::OBBd fit(unsigned int*, int) override {
    if (next_ < boxes_.size()) return boxes_[next_++];
    overrun_ = true;
    return fcl::OBBd();
  }
  void clear() override {}
  bool usedExactly() const { return !overrun_ && next_ == boxes_.size(); }

 private:
  const std::vector<fcl::OBBd>& boxes_;
  std::size_t next_ = 0;
  bool overrun_ = false;
};

// Answers a record's sides in order; computes no rule.
class ReplaySplitter final : public FclSplitter {
 public:
  explicit ReplaySplitter(const std::vector<std::uint8_t>& sides) : sides_(sides) {}
  void set(fcl::Vector3d*, fcl::Triangle*, fcl::BVHModelType) override {}
  void computeRule(const fcl::OBBd&, unsigned int*, int) override {}
  bool apply(const fcl::Vector3d&) const override {
    if (next_ < sides_.size()) return sides_[next_++] != 0;
    overrun_ = true;
    return false;
  }
  void clear() override {}
  bool usedExactly() const { return !overrun_ && next_ == sides_.size(); }

 private:
  const std::vector<std::uint8_t>& sides_;
  mutable std::size_t next_ = 0;
  mutable bool overrun_ = false;
};

// Builds the tree with the given fitter and splitter (null: FCL's own), then gives the model FCL's own back
// (a later refit must not reach a record that has gone).
std::shared_ptr<ObbModel> buildObbTree(const TriangleMesh& mesh, std::shared_ptr<FclFitter> fitter,
                                       std::shared_ptr<FclSplitter> splitter) {
  auto bvh = std::make_shared<ObbModel>();
  const auto own_fitter = bvh->bv_fitter;
  const auto own_splitter = bvh->bv_splitter;
  if (fitter) bvh->bv_fitter = std::move(fitter);
  if (splitter) bvh->bv_splitter = std::move(splitter);
  std::vector<fcl::Vector3d> v;
  v.reserve(mesh.numVertices());
  for (Eigen::Index i = 0; i < mesh.vertices.cols(); ++i) v.emplace_back(mesh.vertices.col(i));
  std::vector<fcl::Triangle> t;
  t.reserve(mesh.numTriangles());
  for (Eigen::Index i = 0; i < mesh.triangles.cols(); ++i)
    t.emplace_back(mesh.triangles(0, i), mesh.triangles(1, i), mesh.triangles(2, i));
  bvh->beginModel();
  bvh->addSubModel(v, t);
  bvh->endModel();
  bvh->computeLocalAABB();  // the mesh's box in its frame, for the callers' quick rejections
  bvh->bv_fitter = own_fitter;
  bvh->bv_splitter = own_splitter;
  return bvh;
}

}  // namespace

std::shared_ptr<fcl::CollisionGeometryd> makeFclMesh(const TriangleMesh& mesh) {
  return buildObbTree(mesh, nullptr, nullptr);
}

std::shared_ptr<fcl::BVHModel<fcl::OBBd>> makeFclMesh(const TriangleMesh& mesh, ObbTreeRecord& record) {
  record.boxes.clear();
  record.sides.clear();
  if (mesh.numTriangles() > 0) record.boxes.reserve(2 * mesh.numTriangles() - 1);
  return buildObbTree(mesh, std::make_shared<RecordingFitter>(record.boxes),
                      std::make_shared<RecordingSplitter>(record.sides));
}

std::shared_ptr<fcl::BVHModel<fcl::OBBd>> replayFclMesh(const TriangleMesh& mesh,
                                                        const ObbTreeRecord& record) {
  // A record of another mesh is caught before the build where the count of boxes tells (2T − 1).
  if (mesh.numTriangles() == 0 || record.boxes.size() != 2 * mesh.numTriangles() - 1) return nullptr;
  auto fitter = std::make_shared<ReplayFitter>(record.boxes);
  auto splitter = std::make_shared<ReplaySplitter>(record.sides);
  auto bvh = buildObbTree(mesh, fitter, splitter);
  if (!fitter->usedExactly() || !splitter->usedExactly()) return nullptr;
  return bvh;
}

std::shared_ptr<fcl::CollisionGeometryd> makeFclGeometry(const CollisionShape& s) {
  switch (s.type) {
    case CollisionShape::Type::Box:
      return std::make_shared<fcl::Boxd>(s.size.x(), s.size.y(), s.size.z());
    case CollisionShape::Type::Cylinder:
      return std::make_shared<fcl::Cylinderd>(s.size[0], s.size[1]);
    case CollisionShape::Type::Sphere:
      return std::make_shared<fcl::Sphered>(s.size[0]);
    case CollisionShape::Type::Mesh:
      return makeFclMesh(*s.mesh);
  }
  return nullptr;
}

}  // namespace tipgrasp::kinematics
