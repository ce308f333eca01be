// KUKA RSI: the packets (rsi_protocol.hpp), the PC side (rsi_arm.hpp) and the simulated controller
// (rsi_simulator.hpp), over UDP on 127.0.0.1. Oracles: the simulator's own record of the angles it
// applied (a second process's view, here a second thread's), the trajectory sampled at the controller's
// cycle, the controller's rules (late limit, correction monitor) driven by a scripted PC peer, and each
// missing or malformed part of a packet named. Timing is never asserted; every wait is bounded.
#include <gtest/gtest.h>

#include <functional>
#include <random>
#include <thread>

#include "tipgrasp/robot_io/rsi_arm.hpp"
#include "tipgrasp/robot_io/rsi_simulator.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::robot_io;
constexpr double kDeg = M_PI / 180.0;

const kinematics::ArmModel& kr5() {
  static const auto arm =
      kinematics::ArmModel::fromUrdfFile(std::string(TIPGRASP_DATA_DIR) + "/arms/kr5/kr5.urdf");
  return arm;
}

rsi::RobotState someState() {
  return {{1.5, -91.25, 88.125, 0.5, 89.0, -3.0}, {1.5, -91.0, 88.0, 0.5, 89.0, -3.0}, 7, 123456789012ull};
}

TEST(RsiProtocol, PacketsRoundTripThroughTheOtherSidesParser) {
  std::string error;
  const auto s = rsi::parseRobotState(rsi::formatRobotState(someState()), &error);
  ASSERT_TRUE(s) << error;
  for (int k = 0; k < 6; ++k) {
    EXPECT_NEAR(s->actual[k], someState().actual[k], 5e-5);
    EXPECT_NEAR(s->setpoint[k], someState().setpoint[k], 5e-5);
  }
  EXPECT_EQ(s->delay, 7);
  EXPECT_EQ(s->ipoc, 123456789012ull);
  const rsi::SensorCorrection c{{0.1234567, -45.0, 90.0, -90.0, 1e-7, 12.5}, 42};
  const auto back = rsi::parseSensorCorrection(rsi::formatSensorCorrection(c), &error);
  ASSERT_TRUE(back) << error;
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(back->correction[k], c.correction[k], 5e-7);
  EXPECT_EQ(back->ipoc, 42u);
  // The ROS driver's packet layout parses too (attributes in another order, whitespace, a Delay).
  const auto ros = rsi::parseRobotState(
      "<Rob TYPE=\"KUKA\">\n <RIst X=\"1\" Y=\"2\" Z=\"3\" A=\"0\" B=\"0\" C=\"0\"/>\n"
      " <AIPos A6=\"6\" A5=\"5\" A4=\"4\" A3=\"3\" A2=\"2\" A1=\"1\"/>\n"
      " <ASPos A1=\"1\" A2=\"2\" A3=\"3\" A4=\"4\" A5=\"5\" A6=\"6\"/>\n <IPOC>1000</IPOC>\n</Rob>",
      &error);
  ASSERT_TRUE(ros) << error;
  EXPECT_EQ(ros->actual[5], 6.0);
  EXPECT_EQ(ros->delay, 0);
}

TEST(RsiProtocol, EveryMissingOrMalformedPartIsNamed) {
  const std::string good = rsi::formatRobotState(someState());
  auto without = [&](const std::string& part, const std::string& with = "") {
    std::string s = good;
    const auto i = s.find(part);
    EXPECT_NE(i, std::string::npos) << part;
    return s.replace(i, part.size(), with);
  };
  const auto aipos =
      good.substr(good.find("<AIPos"), good.find("/>", good.find("<AIPos")) + 2 - good.find("<AIPos"));
  const std::pair<std::string, std::string> cases[] = {
      {without(aipos), "no <AIPos> element"},
      {without("A3=\"88.1250\""), "<AIPos> has no A3"},
      {without("A2=\"-91.2500\"", "A2=\"nan\""), "A2=\"nan\" is not a finite number"},
      {without("A2=\"-91.2500\"", "A2=\"1e999\""), "is not a finite number"},
      {without("<IPOC>123456789012</IPOC>"), "no <IPOC>"},
      {without("123456789012", "12x"), "'12x' is not a count"},
      {without("123456789012", "-5"), "is not a count"},
      {good.substr(0, good.size() / 2), "not XML"},
      {"", "an empty packet"},
      {"<Sen Type=\"ImFree\"></Sen>", "root element <Sen>, expected <Rob>"},
      {without("<Delay D=\"7\" />", "<Delay D=\"x\" />"), "<Delay> has no whole D"},
  };
  for (const auto& [packet, says] : cases) {
    std::string error;
    EXPECT_FALSE(rsi::parseRobotState(packet, &error)) << packet;
    EXPECT_NE(error.find(says), std::string::npos) << "'" << error << "' for " << packet;
  }
  std::string error;
  EXPECT_FALSE(rsi::parseSensorCorrection("<Sen Type=\"ImFree\"><IPOC>1</IPOC></Sen>", &error));
  EXPECT_NE(error.find("no <AK>"), std::string::npos) << error;
}

TEST(RsiProtocol, RandomAndMutatedPacketsNeverCrashTheParsers) {
  std::mt19937 rng(13);
  const std::string seeds[] = {rsi::formatRobotState(someState()),
                               rsi::formatSensorCorrection({{1, 2, 3, 4, 5, 6}, 9})};
  for (int trial = 0; trial < 5000; ++trial) {
    std::string s = seeds[trial % 2];
    if (trial % 5 == 0) {
      s.resize(rng() % 300);
      for (char& c : s) c = static_cast<char>(rng());
    } else {
      for (int e = 1 + static_cast<int>(rng() % 4); e > 0 && !s.empty(); --e) {
        const std::size_t at = rng() % s.size();
        if (rng() % 2)
          s[at] = static_cast<char>(rng());
        else
          s.erase(at, 1 + rng() % 8);
      }
    }
    std::string error;
    if (const auto r = rsi::parseRobotState(s, &error)) {
      for (int k = 0; k < 6; ++k) ASSERT_TRUE(std::isfinite(r->actual[k]) && std::isfinite(r->setpoint[k]));
    } else {
      ASSERT_FALSE(error.empty());
    }
    if (const auto c = rsi::parseSensorCorrection(s, &error)) {
      for (int k = 0; k < 6; ++k) ASSERT_TRUE(std::isfinite(c->correction[k]));
    }
  }
}

// The PC side and a simulated controller on 127.0.0.1, the controller in its own thread.
class RsiLink {
 public:
  explicit RsiLink(RsiSimulatorOptions sim = {}, RsiArmOptions arm = {}) {
    auto pc = std::make_unique<UdpSocket>("127.0.0.1", 0);
    controller_.setPeer("127.0.0.1", pc->port());
    for (int k = 0; k < 6; ++k) sim.max_speed[k] = kr5().velocityLimits()[k] / kDeg;
    sim.cycle_s = arm.cycle_s;
    simulator_ = std::make_unique<RsiSimulator>(controller_, sim);
    arm_ = std::make_unique<RsiArm>(std::move(pc), kr5(), arm);
    thread_ = std::thread([this] { why_ = simulator_->run(stop_); });
  }
  ~RsiLink() { finish(); }
  RsiArm& arm() { return *arm_; }
  /// Stops the controller; its record may be read from then on.
  const RsiSimulator& finish() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    return *simulator_;
  }
  const std::string& why() const { return why_; }

 private:
  UdpSocket controller_{"127.0.0.1", 0};
  std::unique_ptr<RsiSimulator> simulator_;
  std::unique_ptr<RsiArm> arm_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::string why_;
};

Eigen::VectorXd home() {
  return kr5().homeConfiguration();
}

kinematics::JointTrajectory moveBy(const Eigen::VectorXd& from, const Eigen::VectorXd& delta_deg,
                                   double scale = 0.5) {
  return kinematics::JointTrajectory(kinematics::JointPath({from, from + delta_deg * kDeg}),
                                     scale * kr5().velocityLimits(),
                                     scale * scale * kr5().accelerationLimits());
}

Eigen::VectorXd someDelta() {
  return (Eigen::VectorXd(6) << 20, -10, 15, 30, -20, 45).finished();
}

Eigen::VectorXd asRadians(const rsi::AxisDegrees& d) {
  Eigen::VectorXd q(6);
  for (int k = 0; k < 6; ++k) q[k] = d[k] * kDeg;
  return q;
}

TEST(RsiArm, FollowsATrajectoryAtTheControllersCycleAndEndsWhereItEnds) {
  struct Case {
    double cycle;
    bool kr_c2, empty_first;
  };
  for (const Case c : {Case{0.004, false, true}, Case{0.012, true, false}}) {
    SCOPED_TRACE("cycle " + std::to_string(c.cycle));
    RsiSimulatorOptions so;
    so.ipoc_counts_cycles = c.kr_c2;
    so.empty_first = c.empty_first;
    RsiArmOptions ao;
    ao.cycle_s = c.cycle;
    RsiLink link(so, ao);
    const auto r = link.arm().connect(2.0);
    ASSERT_TRUE(r.ok()) << r.message;
    const auto tr = moveBy(home(), someDelta());
    const auto f = link.arm().follow(tr, 2.0);
    ASSERT_TRUE(f.ok()) << f.message;
    const auto trace = link.arm().lastTrace();
    EXPECT_GE(trace.cycles, static_cast<int>(tr.duration() / c.cycle) - 1);
    ArmState st;
    ASSERT_TRUE(link.arm().readState(st).ok());
    EXPECT_LT((st.q - tr.position(tr.duration())).cwiseAbs().maxCoeff(), 1e-5);
    // Back again, then the controller's own record.
    ASSERT_TRUE(link.arm().follow(moveBy(st.q_command, -someDelta()), 2.0).ok());
    link.arm().disconnect();
    const auto& sim = link.finish();
    // The controller applied each sample (6-digit packets), unless a reply came late (a loaded machine):
    // then the arm lags by that cycle's motion.
    if (sim.late() == 0) {
      EXPECT_LT(trace.max_tracking_error, 1e-5);
    }
    ASSERT_FALSE(sim.cycles().empty());
    const auto& first = sim.cycles().front();
    const auto& last = sim.cycles().back();
    EXPECT_LT((asRadians(last.actual) - home()).cwiseAbs().maxCoeff(), 1e-5);
    EXPECT_LT((asRadians(first.actual) - home()).cwiseAbs().maxCoeff(), 1e-9);
    // IPOC advanced by the cycle in ms (KR C4) or by 1 (KR C2) each cycle.
    const auto& second = sim.cycles()[1];
    EXPECT_EQ(second.ipoc - first.ipoc,
              c.kr_c2 ? 1u : static_cast<std::uint64_t>(std::llround(c.cycle * 1000)));
    EXPECT_EQ(sim.malformed(), 0);
  }
}

TEST(RsiArm, RefusesTrajectoriesBeyondTheLimitsAndMovesNothing) {
  RsiLink link;
  ASSERT_TRUE(link.arm().connect(2.0).ok());
  struct Case {
    kinematics::JointTrajectory tr;
    const char* says;
  };
  Eigen::VectorXd far = Eigen::VectorXd::Zero(6);
  far[1] = 150;  // A2 from -90 to 60 deg: beyond its +45 deg
  Eigen::VectorXd big = Eigen::VectorXd::Zero(6);
  big[0] = 100;  // A1 by 100 deg: beyond the 90 deg correction limit
  Eigen::VectorXd shifted = home();
  shifted[3] += 5 * kDeg;
  const Case cases[] = {
      {moveBy(home(), far), "A2 at t = "},
      {kinematics::JointTrajectory(kinematics::JointPath({home(), home() + someDelta() * kDeg}),
                                   2.0 * kr5().velocityLimits(), 100.0 * kr5().accelerationLimits()),
       "faster than its"},
      {moveBy(home(), big), "a correction beyond 90 deg"},
      {moveBy(shifted, someDelta()), "starts 5.000 deg away"},
  };
  for (const auto& c : cases) {
    const auto r = link.arm().follow(c.tr, 1.0);
    EXPECT_EQ(r.status, DriverStatus::LimitViolation) << r.message;
    EXPECT_NE(r.message.find(c.says), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("nothing moved"), std::string::npos) << r.message;
  }
  link.arm().disconnect();
  for (const auto& cycle : link.finish().cycles())
    ASSERT_LT((asRadians(cycle.actual) - home()).cwiseAbs().maxCoeff(), 1e-9);
}

// The index of the first cycle at or after time t, and whether the angles stay constant from `from` on.
std::size_t cycleAt(const RsiSimulator& sim, double t) {
  std::size_t i = 0;
  while (i < sim.cycles().size() && sim.cycles()[i].t < t) ++i;
  return i;
}
bool stillFrom(const RsiSimulator& sim, std::size_t from) {
  for (std::size_t i = from + 1; i < sim.cycles().size(); ++i)
    if (sim.cycles()[i].actual != sim.cycles()[from].actual) return false;
  return true;
}

TEST(RsiArm, ALostLinkOrABadPacketEndsTheMotionAndTheArmStopsWithinTwoCycles) {
  const std::pair<const char*, std::pair<DriverStatus, const char*>> cases[] = {
      {"drop:after=0.3", {DriverStatus::LinkLost, "no packet from the controller within 0.05 s"}},
      {"garble:after=0.3", {DriverStatus::ProtocolError, "not XML"}},
      {"missing:after=0.3", {DriverStatus::ProtocolError, "no <IPOC>"}},
  };
  for (const auto& [fault, expected] : cases) {
    SCOPED_TRACE(fault);
    RsiSimulatorOptions so;
    so.faults.push_back(parseRsiFault(fault));
    RsiLink link(so);
    ASSERT_TRUE(link.arm().connect(2.0).ok());
    const auto tr = moveBy(home(), someDelta());
    ASSERT_GT(tr.duration(), 0.6);  // the fault comes mid-motion
    const auto r = link.arm().follow(tr, 1.0);
    EXPECT_EQ(r.status, expected.first) << r.message;
    EXPECT_NE(r.message.find(expected.second), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("arm kuka-rsi udp://127.0.0.1:"), std::string::npos) << r.message;
    EXPECT_EQ(link.arm().health().status, expected.first);
    const auto& sim = link.finish();
    // From the fault on the controller got no valid reply: the angles stop changing at once.
    const std::size_t at = cycleAt(sim, 0.3);
    if (at < sim.cycles().size()) {
      EXPECT_TRUE(stillFrom(sim, std::min(at + 1, sim.cycles().size() - 1)));
    }
    EXPECT_GT((asRadians(sim.cycles().back().actual) - home()).cwiseAbs().maxCoeff(), 1 * kDeg);  // had moved
  }
}

TEST(RsiArm, StopHoldsTheArmWithinTwoCycles) {
  RsiLink link;
  ASSERT_TRUE(link.arm().connect(2.0).ok());
  DriverResult r;
  std::thread mover([&] { r = link.arm().follow(moveBy(home(), someDelta()), 1.0); });
  std::this_thread::sleep_for(std::chrono::milliseconds(250));
  ASSERT_TRUE(link.arm().stop().ok());
  ArmState st;
  link.arm().readState(st);  // the IPOC of the packet last answered when stop() returned
  mover.join();
  EXPECT_EQ(r.status, DriverStatus::EmergencyStopped) << r.message;
  std::this_thread::sleep_for(std::chrono::milliseconds(60));  // cycles held after the stop
  link.arm().disconnect();
  const auto& sim = link.finish();
  std::size_t i = 0;
  while (i < sim.cycles().size() && sim.cycles()[i].ipoc <= st.ipoc) ++i;
  ASSERT_LT(i + 2, sim.cycles().size());
  EXPECT_TRUE(stillFrom(sim, i + 1));  // the next cycle may carry the last sample; then nothing moves
  EXPECT_GT((asRadians(sim.cycles().back().actual) - home()).cwiseAbs().maxCoeff(), 1 * kDeg);
}

// A scripted PC: answers each <Rob> with `reply(state)` (or nothing for "").
void scriptedPc(UdpSocket& pc, const std::atomic<bool>& stop,
                const std::function<std::string(const rsi::RobotState&)>& reply) {
  char buf[2048];
  while (!stop) {
    const std::size_t n = pc.receive(buf, sizeof buf, 0.01);
    if (n == 0) continue;
    const auto s = rsi::parseRobotState(std::string_view(buf, n), nullptr);
    if (!s) continue;
    const std::string out = reply(*s);
    if (!out.empty()) pc.send(out);
  }
}

TEST(RsiSimulator, StopsRsiAtTheLateLimitAndOnACorrectionBeyondTheMonitor) {
  struct Case {
    std::function<std::string(const rsi::RobotState&)> reply;
    const char* says;
  };
  const Case cases[] = {
      {[](const rsi::RobotState& s) {
         return rsi::formatSensorCorrection({{}, s.ipoc - 4});
       },
       "100 late replies"},
      {[](const rsi::RobotState&) { return std::string(); }, "100 late replies"},
      {[](const rsi::RobotState& s) {
         return rsi::formatSensorCorrection({{0, 0, 95.0, 0, 0, 0}, s.ipoc});
       },
       "correction A3 = 95 deg beyond the monitor 90 deg"},
  };
  for (const auto& c : cases) {
    UdpSocket pc("127.0.0.1", 0), controller("127.0.0.1", 0);
    controller.setPeer("127.0.0.1", pc.port());
    RsiSimulatorOptions o;
    o.duration_s = 5.0;
    RsiSimulator sim(controller, o);
    std::atomic<bool> stop{false};
    std::thread peer([&] { scriptedPc(pc, stop, c.reply); });
    const std::string why = sim.run(stop);
    stop = true;
    peer.join();
    EXPECT_NE(why.find(c.says), std::string::npos) << why;
    EXPECT_EQ(why.rfind("rsi stopped: ", 0), 0u) << why;
  }
  EXPECT_THROW(parseRsiFault("explode"), InvalidArgument);
  EXPECT_THROW(parseRsiFault("drop:after=-1"), InvalidArgument);
  EXPECT_THROW(parseRsiFault("drop:at=1"), InvalidArgument);
  EXPECT_EQ(parseRsiFault("garble:after=2.5").after_s, 2.5);
}

}  // namespace
