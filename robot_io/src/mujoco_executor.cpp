#include "tipgrasp/robot_io/mujoco_executor.hpp"

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cstring>
#include <memory>

#include "detail/mjcf_scene.hpp"
#include "tipgrasp/core/error.hpp"

namespace tipgrasp::robot_io {
namespace {

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

// Loads MJCF text through MuJoCo's virtual file system (2.2 has no load-from-string).
ModelPtr loadXml(const std::string& xml) {
  auto vfs = std::make_unique<mjVFS>();  // ~2 MB: on the heap
  mj_defaultVFS(vfs.get());
  const char* name = "tipgrasp_scene.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0)
    throw ModelError("MuJoCo: could not allocate the scene in its virtual file system");
  const int index = mj_findFileVFS(vfs.get(), name);
  std::memcpy(vfs->filedata[index], xml.data(), xml.size());
  char error[1000] = "";
  ModelPtr model(mj_loadXML(name, vfs.get(), error, sizeof error));
  mj_deleteVFS(vfs.get());
  if (!model) throw ModelError(describeMismatch("MuJoCo scene", "a model MuJoCo compiles", error));
  return model;
}

int id(const mjModel* m, int type, const std::string& name) {
  const int i = mj_name2id(m, type, name.c_str());
  if (i < 0) throw ModelError("MuJoCo scene has no " + name);
  return i;
}

Pose bodyPose(const mjData* d, int body) {
  Pose X = Pose::Identity();
  X.translation() = Eigen::Vector3d(d->xpos[3 * body], d->xpos[3 * body + 1], d->xpos[3 * body + 2]);
  X.linear() = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->xmat + 9 * body);
  return X;
}

Eigen::Vector3d comOf(const mjData* d, int body) {
  return Eigen::Vector3d(d->xipos[3 * body], d->xipos[3 * body + 1], d->xipos[3 * body + 2]);
}

// The simulation of one request: the model, its data and the indices the loop writes and reads.
class Simulation {
 public:
  Simulation(const std::string& xml, const kinematics::Cell& cell, const kinematics::HandModel& hand,
             const std::vector<SceneObject>& objects)
      : model_(loadXml(xml)), data_(mj_makeData(model_.get())), hand_(hand) {
    const mjModel* m = model_.get();
    for (const auto& j : cell.arm->joints()) {
      const int jid = id(m, mjOBJ_JOINT, "arm_" + j.name);
      arm_qpos_.push_back(m->jnt_qposadr[jid]);
      arm_dof_.push_back(m->jnt_dofadr[jid]);
    }
    for (const auto& j : hand.joints())
      hand_qpos_.push_back(
          j.type == kinematics::JointType::Fixed ? -1 : m->jnt_qposadr[id(m, mjOBJ_JOINT, "hand_" + j.name)]);
    hand_root_ = id(m, mjOBJ_BODY, "hand_root");
    for (std::size_t i = 0; i < objects.size(); ++i) {
      const int b = id(m, mjOBJ_BODY, "object_" + std::to_string(i));
      object_body_.push_back(b);
      const int adr = m->jnt_qposadr[m->body_jntadr[b]];
      const Eigen::Quaterniond q(objects[i].X_WO.linear());
      const Eigen::Vector3d p = objects[i].X_WO.translation();
      const double init[7] = {p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z()};
      std::copy(init, init + 7, data_->qpos + adr);
    }
  }

  // Sets the arm's joints (exactly: positions and velocities) and the hand's servo targets.
  void command(const Eigen::VectorXd& q_arm, const Eigen::VectorXd& qd_arm, const Eigen::VectorXd& q_hand) {
    for (std::size_t k = 0; k < arm_qpos_.size(); ++k) {
      data_->qpos[arm_qpos_[k]] = q_arm[static_cast<Eigen::Index>(k)];
      data_->qvel[arm_dof_[k]] = qd_arm[static_cast<Eigen::Index>(k)];
    }
    for (int k = 0; k < hand_.numActuated(); ++k) data_->ctrl[k] = q_hand[k];
  }
  // Puts the hand's joints (mimics included) at q_hand.
  void setHand(const Eigen::VectorXd& q_hand) {
    for (std::size_t j = 0; j < hand_.joints().size(); ++j) {
      const auto& joint = hand_.joints()[j];
      if (hand_qpos_[j] >= 0 && joint.source >= 0)
        data_->qpos[hand_qpos_[j]] = joint.offset + joint.multiplier * q_hand[joint.source];
    }
  }
  void forward() { mj_forward(model_.get(), data_.get()); }
  void step() { mj_step(model_.get(), data_.get()); }
  double time() const { return data_->time; }
  Pose X_WH() const { return bodyPose(data_.get(), hand_root_); }
  Pose X_WObject(std::size_t i = 0) const { return bodyPose(data_.get(), object_body_[i]); }
  Eigen::Vector3d com(std::size_t i = 0) const { return comOf(data_.get(), object_body_[i]); }
  double timestep() const { return model_->opt.timestep; }
  // The robot and the objects now.
  ExecutionSnapshot snapshot(const std::string& name, const Eigen::VectorXd& q_arm) const {
    ExecutionSnapshot s{name, time(), q_arm, Eigen::VectorXd::Zero(hand_.numActuated()), {}};
    for (std::size_t j = 0; j < hand_.joints().size(); ++j) {  // each actuated joint's first driven joint
      const auto& joint = hand_.joints()[j];
      if (hand_qpos_[j] >= 0 && joint.source >= 0 && joint.multiplier != 0.0 &&
          j == firstDriven(joint.source))
        s.q_hand[joint.source] = (data_->qpos[hand_qpos_[j]] - joint.offset) / joint.multiplier;
    }
    for (std::size_t i = 0; i < object_body_.size(); ++i) s.X_WO.push_back(X_WObject(i));
    return s;
  }

 private:
  ModelPtr model_;
  DataPtr data_;
  const kinematics::HandModel& hand_;
  std::vector<int> arm_qpos_, arm_dof_, hand_qpos_, object_body_;
  int hand_root_ = 0;

  std::size_t firstDriven(int source) const {
    for (std::size_t j = 0; j < hand_.joints().size(); ++j)
      if (hand_qpos_[j] >= 0 && hand_.joints()[j].source == source) return j;
    return hand_.joints().size();
  }
};

}  // namespace

void checkPhysicsOptions(const PhysicsOptions& o) {
  requireOption(o.timestep > 0.0, "PhysicsOptions.timestep", "s > 0", o.timestep);
  requireOption(o.friction >= 0.0, "PhysicsOptions.friction", ">= 0", o.friction);
  requireOption(o.density > 0.0, "PhysicsOptions.density", "kg/m^3 > 0", o.density);
  requireOption(o.hand_stiffness > 0.0, "PhysicsOptions.hand_stiffness", "N m/rad > 0", o.hand_stiffness);
  requireOption(o.hand_torque_limit > 0.0, "PhysicsOptions.hand_torque_limit", "N m > 0",
                o.hand_torque_limit);
  requireOption(o.fingertip_link_erosion >= 0.0, "PhysicsOptions.fingertip_link_erosion", "m >= 0",
                o.fingertip_link_erosion);
  requireOption(o.other_link_erosion >= 0.0, "PhysicsOptions.other_link_erosion", "m >= 0",
                o.other_link_erosion);
  requireOption(o.pad_radius > 0.0, "PhysicsOptions.pad_radius", "m > 0", o.pad_radius);
  requireOption(o.rolling_friction >= 0.0, "PhysicsOptions.rolling_friction", "m >= 0", o.rolling_friction);
  requireOption(o.contact_time_constant >= 2.0 * o.timestep, "PhysicsOptions.contact_time_constant",
                "s >= 2 timesteps", o.contact_time_constant);
  requireOption(o.settle_time >= 0.0, "PhysicsOptions.settle_time", "s >= 0", o.settle_time);
  requireOption(o.push_tolerance > 0.0, "PhysicsOptions.push_tolerance", "m > 0", o.push_tolerance);
  requireOption(o.slip_tolerance > 0.0, "PhysicsOptions.slip_tolerance", "m > 0", o.slip_tolerance);
}

Json toJson(const PhysicsOptions& o) {
  return Json{{"timestep_s", o.timestep},
              {"friction", o.friction},
              {"density_kg_m3", o.density},
              {"hand_stiffness_nm_rad", o.hand_stiffness},
              {"hand_torque_limit_nm", o.hand_torque_limit},
              {"fingertip_link_erosion_m", o.fingertip_link_erosion},
              {"other_link_erosion_m", o.other_link_erosion},
              {"pad_radius_m", o.pad_radius},
              {"rolling_friction_m", o.rolling_friction},
              {"contact_time_constant_s", o.contact_time_constant},
              {"settle_time_s", o.settle_time},
              {"push_tolerance_m", o.push_tolerance},
              {"slip_tolerance_m", o.slip_tolerance}};
}

MujocoExecutor::MujocoExecutor(std::shared_ptr<const kinematics::Cell> cell,
                               const kinematics::HandModel& hand, const PhysicsOptions& options)
    : cell_(std::move(cell)), hand_(&hand), options_(options) {
  if (!cell_ || !cell_->arm)
    throw InvalidArgument(describeMismatch("MujocoExecutor", "a cell with an arm", "none"));
  checkPhysicsOptions(options_);
}

namespace {
std::vector<SceneObject> allObjects(const ExecutionRequest& r) {
  if (!r.target.object)
    throw InvalidArgument(describeMismatch("ExecutionRequest.target", "an object", "none"));
  std::vector<SceneObject> all{r.target};
  for (const auto& o : r.others) {
    if (!o.object)
      throw InvalidArgument(describeMismatch("ExecutionRequest.others", "objects", "a null one"));
    all.push_back(o);
  }
  for (const auto& o : all)
    if (!o.object->hasMesh())
      throw InvalidArgument(describeMismatch("ExecutionRequest object '" + o.object->name() + "'",
                                             "a mesh (physics needs a solid)", "a point cloud"));
  return all;
}
}  // namespace

std::string MujocoExecutor::sceneXml(const ExecutionRequest& request) const {
  return detail::mjcfScene(*cell_, *hand_, allObjects(request), options_);
}

ExecutionResult MujocoExecutor::execute(const ExecutionRequest& request) const {
  const auto start = std::chrono::steady_clock::now();
  ExecutionResult r;
  r.X_WO_final = request.target.X_WO;
  if (!request.motion || !request.motion->planned()) {
    r.outcome = ExecutionOutcome::Unreachable;
    r.reason = request.motion
                   ? std::string(grasping::toString(request.motion->status)) + ": " + request.motion->reason
                   : "no motion";
    return r;
  }
  const auto& motion = *request.motion;
  const auto objects = allObjects(request);
  Simulation sim(detail::mjcfScene(*cell_, *hand_, objects, options_), *cell_, *hand_, objects);
  const auto first = motion.at(0.0);
  sim.command(first.q_arm, first.qd_arm, first.q_hand);
  sim.setHand(first.q_hand);
  sim.forward();
  r.snapshots.push_back(sim.snapshot("start", first.q_arm));
  const Eigen::Vector3d com0 = sim.com();
  const double t_close = motion.segmentStart(3), t_lift = motion.segmentStart(4),
               t_carry = motion.segmentStart(5), t_release = motion.segmentStart(6),
               t_end = motion.duration() + options_.settle_time;
  Eigen::Vector3d com_H0 = Eigen::Vector3d::Zero();
  bool gripped = false;
  std::vector<double> segment_end;  // s; the next snapshot is at the end of segment next_end
  for (std::size_t i = 0; i < motion.segments.size(); ++i)
    segment_end.push_back(motion.segmentStart(static_cast<int>(i + 1)));
  std::size_t next_end = 0;
  Eigen::VectorXd q_arm = first.q_arm;
  while (sim.time() < t_end) {
    const double t = sim.time();
    const auto s = motion.at(t);
    q_arm = s.q_arm;
    sim.command(s.q_arm, t < motion.duration() ? s.qd_arm : Eigen::VectorXd::Zero(s.qd_arm.size()), s.q_hand);
    sim.step();
    for (; next_end < segment_end.size() && sim.time() >= segment_end[next_end]; ++next_end)
      r.snapshots.push_back(sim.snapshot(motion.segments[next_end].name, q_arm));
    if (sim.time() < t_lift) {
      if (sim.time() < t_close)
        r.push_before_contact = std::max(r.push_before_contact, (sim.com() - com0).norm());
      continue;
    }
    if (!gripped) {
      gripped = true;
      if (r.push_before_contact > options_.push_tolerance) {
        r.outcome = ExecutionOutcome::TippedBeforeContact;
        r.reason = "the object moved " + formatValue(r.push_before_contact) + " m before the fingers closed";
        break;
      }
      com_H0 = sim.X_WH().inverse() * sim.com();
    }
    if (sim.time() < t_release) {
      const double slip = (sim.X_WH().inverse() * sim.com() - com_H0).norm();
      double& worst = sim.time() < t_carry ? r.lift_slip : r.carry_slip;
      worst = std::max(worst, slip);
      if (slip > options_.slip_tolerance) {
        r.outcome = ExecutionOutcome::Slipped;
        r.reason = std::string("the object left the hand during the ") +
                   (sim.time() < t_carry ? "lift" : "carry") + " (" + formatValue(slip) + " m)";
        break;
      }
    }
  }
  r.snapshots.push_back(sim.snapshot(r.reason.empty() ? "end" : "stopped", q_arm));
  r.X_WO_final = sim.X_WObject();
  r.in_bin = cell_->bin.contains(sim.com());
  if (r.reason.empty()) {
    r.outcome = r.in_bin ? ExecutionOutcome::Succeeded : ExecutionOutcome::NotInBin;
    if (!r.in_bin) r.reason = "the object came to rest outside the bin";
  }
  r.executed_s = sim.time();
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace tipgrasp::robot_io
