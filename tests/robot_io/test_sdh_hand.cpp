// The SDH driver (sdh_hand.hpp) against the emulated hand (sdh_emulator.hpp) over real transports a test
// creates itself: a pseudo-terminal pair and TCP on 127.0.0.1. Oracles: the emulator's own state (read
// after its thread stopped), the trapezoidal profile's time as a lower bound of a wait, and each injected
// fault's named status. No wait is unbounded: every test ends in seconds even if the driver hung.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "emulated_devices.hpp"
#include "tipgrasp/robot_io/sdh_hand.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::robot_io;
using tipgrasp::robot_io::test::EmulatedHand;
using Clock = std::chrono::steady_clock;
constexpr double kDeg = M_PI / 180.0;

const kinematics::HandModel& sdhModel() {
  static const auto hand =
      kinematics::HandModel::fromUrdfFile(std::string(TIPGRASP_DATA_DIR) + "/hands/sdh/sdh.urdf");
  return hand;
}

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::unique_ptr<SdhHand> connectHand(const std::string& port, SdhHandOptions options = {}) {
  auto hand = std::make_unique<SdhHand>(openStream(parsePortSpec(port, "test"), 1.0), sdhModel(), options);
  const auto r = hand->connect();
  EXPECT_TRUE(r.ok()) << r.message;
  if (r.ok()) {
    const auto p = hand->setPower(true);
    EXPECT_TRUE(p.ok()) << p.message;
  }
  return hand;
}

// A configuration well inside the limits, and half the firmware's speeds.
Eigen::VectorXd someTarget() {
  return (Eigen::VectorXd(7) << 20, 30, -25, 15, 40, -35, 10).finished() * kDeg;
}
Eigen::VectorXd halfSpeed() {
  return 0.5 * sdhModel().velocityLimits();
}

// The longest axis's time from rest to rest at the given speeds and the firmware's accelerations, s.
double profileTime(const Eigen::VectorXd& from, const Eigen::VectorXd& to, const Eigen::VectorXd& speed) {
  double t = 0.0;
  for (int k = 0; k < 7; ++k) {
    const double d = std::abs(to[k] - from[k]) / kDeg, v = speed[k] / kDeg,
                 a = SdhEmulator::kMaxAcceleration[k];
    if (d > 0) t = std::max(t, d >= v * v / a ? d / v + v / a : 2.0 * std::sqrt(d / a));
  }
  return t;
}

void moveAndWait(SdhHand& hand, const Eigen::VectorXd& target) {
  HandState before;
  ASSERT_TRUE(hand.readState(before, false).ok());
  const auto t0 = Clock::now();
  const auto m = hand.move(target, halfSpeed());
  ASSERT_TRUE(m.ok()) << m.message;
  const auto w = hand.waitForMotion(5.0);
  ASSERT_TRUE(w.ok()) << w.message;
  EXPECT_GE(since(t0), profileTime(before.q, target, halfSpeed()) - 0.005);  // waited for the move
  HandState after;
  ASSERT_TRUE(hand.readState(after, true).ok());
  EXPECT_LT((after.q - target).cwiseAbs().maxCoeff(), 0.001 * kDeg);  // the replies' %.3f
  for (int k = 0; k < 7; ++k) EXPECT_FALSE(after.moving[k]) << k;
  EXPECT_EQ(after.temperatures.size(), 9);
}

TEST(SdhHand, ConnectsMovesAndWaitsOverAPseudoTerminalAndOverTcpInAsciiAndBinary) {
  for (const bool tcp : {false, true})
    for (const bool binary : {false, true}) {
      SCOPED_TRACE(std::string(tcp ? "tcp" : "pty") + (binary ? " binary" : " ascii"));
      SdhEmulatorOptions eo;
      eo.binary_crc = !tcp;  // CRC16 on RS232 only
      EmulatedHand emulated(tcp, eo);
      SdhHandOptions ho;
      ho.binary = binary;
      ho.binary_crc = !tcp;
      auto hand = connectHand(emulated.port(), ho);
      EXPECT_EQ(hand->firmware(), "0.0.3.3");
      EXPECT_NEAR(hand->firmwareVelocityLimits()[0], 80 * kDeg, 1e-6);  // the model's 1.396263 rad/s
      moveAndWait(*hand, someTarget());
      moveAndWait(*hand, sdhModel().openConfiguration());
      hand.reset();  // powers the axes off
      const auto& e = emulated.finish();
      EXPECT_EQ(e.movesStarted(), 2);
      EXPECT_EQ(e.axisState(3), sdh::AxisState::Disabled);
    }
}

TEST(SdhHand, RefusesTargetsAndSpeedsBeyondTheLimitsAndMovesNothing) {
  EmulatedHand emulated(false);
  auto hand = connectHand(emulated.port());
  Eigen::VectorXd q = someTarget();
  q[0] = -5 * kDeg;  // the knuckle's range is [0, 90] deg
  auto r = hand->move(q, halfSpeed());
  EXPECT_EQ(r.status, DriverStatus::LimitViolation);
  EXPECT_NE(r.message.find("axis 0 target -5.000 deg outside"), std::string::npos) << r.message;
  Eigen::VectorXd v = halfSpeed();
  v[4] = 1.01 * sdhModel().velocityLimits()[4];
  r = hand->move(someTarget(), v);
  EXPECT_EQ(r.status, DriverStatus::LimitViolation);
  EXPECT_NE(r.message.find("axis 4 speed"), std::string::npos) << r.message;
  r = hand->move(Eigen::VectorXd::Zero(6), halfSpeed());
  EXPECT_EQ(r.status, DriverStatus::LimitViolation);
  // A move without a speed for an axis that must move would never end.
  v = halfSpeed();
  v[2] = 0.0;
  EXPECT_EQ(hand->move(someTarget(), v).status, DriverStatus::LimitViolation);
  hand.reset();
  EXPECT_EQ(emulated.finish().movesStarted(), 0);
}

TEST(SdhHand, AMoveWithoutPowerSaysTheAxesAreDisabled) {
  EmulatedHand emulated(true);
  auto hand = connectHand(emulated.port());
  ASSERT_TRUE(hand->setPower(false).ok());
  ASSERT_TRUE(hand->move(someTarget(), halfSpeed()).ok());
  const auto r = hand->waitForMotion(1.0);
  EXPECT_EQ(r.status, DriverStatus::DeviceError);
  EXPECT_NE(r.message.find("disabled (powered off)"), std::string::npos) << r.message;
  EXPECT_EQ(hand->checkHealth().status, DriverStatus::DeviceError);
}

struct FaultCase {
  const char* fault;
  bool tcp;
  DriverStatus status;
  const char* says;
};

TEST(SdhHand, EachInjectedFaultEndsTheWaitWithItsNamedStatus) {
  const FaultCase cases[] = {
      {"stall:axis=4,after=0.02", false, DriverStatus::Stalled, "axes 4 still moving after 2 s"},
      {"drop:after=0.05", true, DriverStatus::LinkLost, "closed by the peer"},
      {"drop:after=0.05", false, DriverStatus::LinkLost, "no reply"},
      {"garble:after=0.05", false, DriverStatus::ProtocolError, "garbled reply"},
      {"over_temperature:after=0.05", true, DriverStatus::OverTemperature, "C (limit 70 C)"},
      {"slow:delay=0.3,after=0.05", true, DriverStatus::LinkLost, "within 0.03 s"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(std::string(c.fault) + (c.tcp ? " tcp" : " pty"));
    SdhEmulatorOptions o;
    o.faults.push_back(parseSdhFault(c.fault));
    EmulatedHand emulated(c.tcp, o);
    auto hand = connectHand(emulated.port());
    ASSERT_TRUE(hand->move(someTarget(), halfSpeed()).ok());
    const auto t0 = Clock::now();
    const auto r = hand->waitForMotion(2.0);
    EXPECT_EQ(r.status, c.status) << toString(r.status) << ": " << r.message;
    EXPECT_NE(r.message.find(c.says), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("hand sdh "), std::string::npos) << r.message;  // names the device
    EXPECT_LT(since(t0), 5.0);                                               // no hang
    if (c.status == DriverStatus::ProtocolError) {
      EXPECT_GE(hand->retriesMade(), 3);
    }
    if (c.status == DriverStatus::LinkLost) {
      const auto again = hand->readState(*std::make_unique<HandState>(), false);
      EXPECT_EQ(again.status, DriverStatus::NotConnected);  // at once, no second time-out
    }
  }
}

TEST(SdhHand, AnAxisThatStopsShortOfItsTargetIsStalledAtOnceWhenAskedTo) {
  SdhEmulatorOptions o;
  o.faults.push_back(parseSdhFault("stall:axis=4,after=0.1"));
  EmulatedHand emulated(false, o);
  auto hand = connectHand(emulated.port());
  ASSERT_TRUE(hand->move(someTarget(), halfSpeed()).ok());
  const auto t0 = Clock::now();
  const auto r = hand->waitForMotion(5.0, {}, 0.04);
  EXPECT_EQ(r.status, DriverStatus::Stalled) << r.message;
  EXPECT_NE(r.message.find("axis 4 has not moved for 0.04 s"), std::string::npos) << r.message;
  EXPECT_LT(since(t0), 2.0);  // long before the 5 s time-out
}

TEST(SdhHand, RepliesSlowerThanTheFirmwareButWithinTheTimeoutAreFine) {
  SdhEmulatorOptions o;
  o.faults.push_back(parseSdhFault("slow:delay=0.01,move=0"));
  EmulatedHand emulated(true, o);
  auto hand = connectHand(emulated.port());
  moveAndWait(*hand, someTarget());
}

TEST(SdhHand, TheEmergencyStopPowersOffAndHoldsTheTargetsWhereTheAxesAre) {
  EmulatedHand emulated(false);
  auto hand = connectHand(emulated.port());
  ASSERT_TRUE(hand->move(someTarget(), halfSpeed()).ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto r = hand->emergencyStop();
  ASSERT_TRUE(r.ok()) << r.message;
  HandState s;
  ASSERT_TRUE(hand->readState(s, false).ok());
  hand.reset();
  const auto& e = emulated.finish();
  for (int k = 0; k < 7; ++k) {
    EXPECT_EQ(e.axisState(k), sdh::AxisState::Disabled) << k;
    EXPECT_NEAR(e.positions()[k], s.q[k] / kDeg, 1e-3) << k;  // stopped where it was read
  }
  EXPECT_GT(std::abs(e.positions()[4]), 1.0);   // it had moved
  EXPECT_LT(std::abs(e.positions()[4]), 40.0);  // and not arrived
}

// A firmware before 0.0.3.1 prints "@" lines, and a hand just powered may send stray bytes: a scripted
// peer on a pseudo-terminal answers the connection sequence so.
TEST(SdhHand, TheConnectionSequenceSkipsStrayBytesAndDebugLines) {
  PseudoTerminal pty;
  auto master = pty.takeMaster();
  std::atomic<bool> stop{false};
  std::vector<std::string> heard;
  std::thread peer([&] {
    std::string in;
    char buf[256];
    while (!stop) {
      std::size_t n = 0;
      try {
        n = master->read(buf, sizeof buf, 0.005);
      } catch (const LinkError&) {
        return;
      }
      in.append(buf, n);
      for (auto nl = in.find('\n'); nl != std::string::npos; nl = in.find('\n')) {
        const std::string line = in.substr(0, nl);
        in.erase(0, nl + 1);
        heard.push_back(line);
        if (line == " \r")
          master->write("\x13garbage", 1.0);
        else if (line == "ver\r")
          master->write("@Enter ver\r\nVER=0.0.2.9\r\n", 1.0);
        else if (line == "vlim\r")
          master->write("VLIM=80,100,100,100,100,100,100\r\n", 1.0);
        else if (line == "alim\r")
          master->write("@x\r\nALIM=5000,400,1500,400,1500,400,1500\r\n", 1.0);
        else if (line == "con\r")
          master->write("CON=0\r\n", 1.0);
        else
          master->write("E1\r\n", 1.0);
      }
    }
  });
  SdhHandOptions o;
  o.power_off_on_close = false;
  {
    SdhHand hand(openSerial(pty.slavePath()), sdhModel(), o);
    const auto r = hand.connect();
    EXPECT_TRUE(r.ok()) << r.message;
    EXPECT_EQ(hand.firmware(), "0.0.2.9");
  }
  stop = true;
  peer.join();
  EXPECT_EQ(heard, (std::vector<std::string>{" \r", "ver\r", "vlim\r", "alim\r", "con\r"}));
}

TEST(SdhHand, PortNamesAreParsedAndNeverDefaultToAHost) {
  auto p = parsePortSpec("tcp://192.168.1.42", "--hand-port");
  EXPECT_EQ(p.kind, PortSpec::Kind::Tcp);
  EXPECT_EQ(p.host, "192.168.1.42");
  EXPECT_EQ(p.port, 23);  // the SDH's
  p = parsePortSpec("tcp://[::1]:5023", "--hand-port");
  EXPECT_EQ(p.host, "[::1]");
  EXPECT_EQ(p.port, 5023);
  p = parsePortSpec("serial:/dev/ttyUSB0", "--hand-port");
  EXPECT_EQ(p.kind, PortSpec::Kind::Serial);
  EXPECT_EQ(p.path, "/dev/ttyUSB0");
  p = parsePortSpec("udp://0.0.0.0:49152", "--arm-port");
  EXPECT_EQ(p.kind, PortSpec::Kind::Udp);
  EXPECT_EQ(p.port, 49152);
  for (const char* bad : {"tcp://", "tcp://:23", "192.168.1.1:23", "serial:ttyUSB0", "tcp://h:99999",
                          "udp://h", "tcp://h:2x"}) {
    try {
      parsePortSpec(bad, "--hand-port");
      ADD_FAILURE() << bad;
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find("--hand-port: expected"), std::string::npos) << e.what();
    }
  }
  // A port nobody listens on is a clear link error, not a hang.
  int port = 0;
  {
    TcpListener gone("127.0.0.1", 0);
    port = gone.port();
  }
  try {
    connectTcp("127.0.0.1", port, 0.5);
    ADD_FAILURE() << "connected to a closed port";
  } catch (const LinkError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot connect to tcp://127.0.0.1:"), std::string::npos)
        << e.what();
  }
}

}  // namespace
