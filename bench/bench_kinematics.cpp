// Kinematics speed figures for later work to report ratios against. Run: build/release/bench/bench_kinematics
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <benchmark/benchmark.h>

#include <assimp/Importer.hpp>

#include "tipgrasp/core/grasp_code.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/kinematics/arm_inverse_kinematics.hpp"
#include "tipgrasp/kinematics/arm_model.hpp"
#include "tipgrasp/kinematics/configuration_sampling.hpp"
#include "tipgrasp/kinematics/fcl_geometry.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"
#include "tipgrasp/kinematics/mesh_io.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::kinematics;

const HandModel& sdh() {
  static const HandModel m = HandModel::fromUrdfFile(std::string(TIPGRASP_DATA_DIR) + "/hands/sdh/sdh.urdf");
  return m;
}

std::vector<Eigen::VectorXd> randomConfigurations(int n) {
  Rng rng(1);
  std::vector<Eigen::VectorXd> qs;
  for (int i = 0; i < n; ++i) qs.push_back(sampleUniformConfiguration(sdh(), rng));
  return qs;
}

void BM_ForwardKinematics(benchmark::State& state) {
  const auto qs = randomConfigurations(1024);
  HandData d(sdh());
  std::size_t i = 0;
  for (auto _ : state) {
    forwardKinematics(sdh(), qs[i++ & 1023], d);
    benchmark::DoNotOptimize(d.X_HL.data());
  }
}
BENCHMARK(BM_ForwardKinematics);

void BM_FingertipContactsAndGraspCode(benchmark::State& state) {
  const auto qs = randomConfigurations(1024);
  HandData d(sdh());
  std::size_t i = 0;
  for (auto _ : state) {
    const auto tips = fingertipContacts(sdh(), qs[i++ & 1023], d);
    benchmark::DoNotOptimize(computeGraspCode(tips).values.data());
  }
}
BENCHMARK(BM_FingertipContactsAndGraspCode);

void BM_FingertipJacobians(benchmark::State& state) {
  const auto qs = randomConfigurations(1024);
  HandData d(sdh());
  std::size_t i = 0;
  for (auto _ : state) {
    forwardKinematics(sdh(), qs[i++ & 1023], d);
    for (int f = 0; f < 3; ++f) benchmark::DoNotOptimize(fingertipJacobian(sdh(), d, f).J_p.data());
  }
}
BENCHMARK(BM_FingertipJacobians);

void BM_SelfCollisionCheck(benchmark::State& state) {
  const auto qs = randomConfigurations(1024);
  std::vector<HandData> ds(1024, HandData(sdh()));
  for (int i = 0; i < 1024; ++i) forwardKinematics(sdh(), qs[i], ds[i]);
  const SelfCollisionChecker checker(sdh());
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(checker.inCollision(ds[i++ & 1023]));
}
BENCHMARK(BM_SelfCollisionCheck);

void BM_FreeSamples(benchmark::State& state) {
  const SelfCollisionChecker checker(sdh());
  Rng rng(2);
  std::size_t attempts = 0, kept = 0;
  for (auto _ : state) {
    const auto r = sampleFreeConfigurations(sdh(), checker, 1000, rng);
    attempts += r.attempts;
    kept += static_cast<std::size_t>(r.samples.cols());
  }
  state.SetItemsProcessed(static_cast<int64_t>(kept));
  state.counters["rejection_rate"] = 1.0 - static_cast<double>(kept) / static_cast<double>(attempts);
}
BENCHMARK(BM_FreeSamples)->Unit(benchmark::kMillisecond);

const ArmModel& kr5() {
  static const ArmModel m = ArmModel::fromUrdfFile(std::string(TIPGRASP_DATA_DIR) + "/arms/kr5/kr5.urdf");
  return m;
}

// 1024 reachable KR5 tip poses from joint sets uniform within the limits.
std::vector<Pose> kr5TipPoses() {
  Rng rng(2);
  std::vector<Pose> poses;
  for (int i = 0; i < 1024; ++i) {
    Eigen::VectorXd q(6);
    for (int k = 0; k < 6; ++k) q[k] = rng.uniform(kr5().lowerLimits()[k], kr5().upperLimits()[k]);
    poses.push_back(armTipPose(kr5(), q));
  }
  return poses;
}

// One analytic IK call: all solutions within the limits (with A6's turn equivalents), sorted by distance to
// the home configuration.
void BM_ArmInverseKinematics(benchmark::State& state) {
  const auto poses = kr5TipPoses();
  std::size_t i = 0, solutions = 0;
  for (auto _ : state) {
    const auto ik = inverseKinematics(kr5(), poses[i++ & 1023]);
    solutions += ik.solutions.size();
    benchmark::DoNotOptimize(ik.solutions.data());
  }
  state.counters["solutions_per_call"] =
      static_cast<double>(solutions) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_ArmInverseKinematics);

// The OPW branches alone (8 candidate joint sets, no limits, no sorting).
void BM_OpwInverse(benchmark::State& state) {
  const auto poses = kr5TipPoses();
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(opwInverse(*kr5().opw(), poses[i++ & 1023]).q.data());
}
BENCHMARK(BM_OpwInverse);

void BM_ArmTipPose(benchmark::State& state) {
  Rng rng(3);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  for (auto _ : state) {
    q[0] = rng.uniform(-1, 1);
    benchmark::DoNotOptimize(armTipPose(kr5(), q).data());
  }
}
BENCHMARK(BM_ArmTipPose);

// Loading a bundled object's mesh: tipgrasp's STL/PLY readers (loadTriangleMesh) against Assimp's import with
// the flags mesh_io.cpp used before them (the same triangles: tests/kinematics/test_mesh_formats.cpp).
const char* kMeshes[] = {"rivella.ply", "crayola.ply", "cheezit.stl", "glue_mm.stl"};

void BM_LoadMeshOwnReader(benchmark::State& state) {
  const std::string file = std::string(TIPGRASP_DATA_DIR) + "/objects/" + kMeshes[state.range(0)];
  state.SetLabel(kMeshes[state.range(0)]);
  for (auto _ : state) benchmark::DoNotOptimize(loadTriangleMesh(file).vertices.data());
}
BENCHMARK(BM_LoadMeshOwnReader)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);

void BM_LoadMeshAssimp(benchmark::State& state) {
  const std::string file = std::string(TIPGRASP_DATA_DIR) + "/objects/" + kMeshes[state.range(0)];
  state.SetLabel(kMeshes[state.range(0)]);
  for (auto _ : state) {
    Assimp::Importer importer;
    benchmark::DoNotOptimize(importer.ReadFile(
        file, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType));
  }
}
BENCHMARK(BM_LoadMeshAssimp)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);

// A mesh's OBB tree: FCL's build (a fit per node) against its replay from a record of that build (the same
// nodes: tests/kinematics/test_fcl_geometry.cpp). Arg 0: FCL's build; 1: the replay.
void BM_ObbTreeBuild(benchmark::State& state) {
  const TriangleMesh mesh =
      loadTriangleMesh(std::string(TIPGRASP_DATA_DIR) + "/objects/" + kMeshes[state.range(1)]);
  state.SetLabel(std::string(state.range(0) ? "replay " : "fcl ") + kMeshes[state.range(1)]);
  ObbTreeRecord record;
  makeFclMesh(mesh, record);
  for (auto _ : state) {
    if (state.range(0))
      benchmark::DoNotOptimize(replayFclMesh(mesh, record));
    else
      benchmark::DoNotOptimize(makeFclMesh(mesh));
  }
}
BENCHMARK(BM_ObbTreeBuild)->ArgsProduct({{0, 1}, {0, 1, 2, 3}})->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
