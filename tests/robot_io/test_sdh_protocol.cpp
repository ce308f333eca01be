// The SDH's wire protocol (sdh_protocol.hpp) and the emulated hand's axes (sdh_emulator.hpp), against
// independent oracles: the CRC against the catalogue's check value of CRC-16/MCRF4XX and a bit-by-bit
// division; frames and lines round-tripped through the other side's parser; every corruption of a frame
// caught; random and mutated input parsed without a crash (the suite also runs under ASan and UBSan); the
// emulated axes' arrival times against the trapezoidal profile's closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/robot_io/sdh_emulator.hpp"
#include "tipgrasp/robot_io/sdh_protocol.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::robot_io;

// CRC-16 with the reflected polynomial, one bit at a time (the textbook division, no table).
std::uint16_t bitwiseCrc(const std::vector<std::uint8_t>& bytes) {
  std::uint16_t crc = 0xFFFF;
  for (const std::uint8_t b : bytes) {
    crc ^= b;
    for (int k = 0; k < 8; ++k) crc = (crc & 1) ? static_cast<std::uint16_t>((crc >> 1) ^ 0x8408) : crc >> 1;
  }
  return crc;
}

TEST(SdhProtocol, Crc16IsTheCatalogueMcrf4xxAndMatchesABitwiseDivision) {
  const std::string check = "123456789";
  // The catalogue of parametrised CRCs (Greg Cook's "CRC RevEng"): CRC-16/MCRF4XX, poly 0x1021 reflected,
  // init 0xFFFF, no final XOR, check 0x6F91.
  EXPECT_EQ(sdh::crc16(reinterpret_cast<const std::uint8_t*>(check.data()), check.size()), 0x6F91);
  std::mt19937 rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<std::uint8_t> bytes(rng() % 64);
    for (auto& b : bytes) b = static_cast<std::uint8_t>(rng());
    const std::uint16_t crc = sdh::crc16(bytes.data(), bytes.size());
    ASSERT_EQ(crc, bitwiseCrc(bytes));
    // A reflected CRC without a final XOR leaves remainder 0 over the message and its CRC, low byte first.
    bytes.push_back(static_cast<std::uint8_t>(crc & 0xFF));
    bytes.push_back(static_cast<std::uint8_t>(crc >> 8));
    ASSERT_EQ(sdh::crc16(bytes.data(), bytes.size()), 0);
  }
}

TEST(SdhProtocol, BinaryFramesRoundTripAndEveryCorruptedByteIsCaught) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> angle(-90.0f, 90.0f);
  for (const bool response : {false, true}) {
    sdh::AxisValues v{};
    for (auto& x : v) x = angle(rng);
    const auto bytes = response ? sdh::encodeResponse(sdh::binary::kPos, 0, v, true)
                                : sdh::encodeRequest(sdh::binary::kP, v, true);
    ASSERT_EQ(bytes.size(), response ? 34u : 33u);
    const auto d = sdh::decodeFrame(bytes.data(), bytes.size(), response, true);
    ASSERT_EQ(d.status, sdh::DecodeStatus::Complete) << d.error;
    EXPECT_EQ(d.consumed, bytes.size());
    ASSERT_TRUE(d.frame.values);
    for (int k = 0; k < sdh::kNumAxes; ++k) EXPECT_EQ((*d.frame.values)[k], v[k]);
    // Each proper prefix asks for more; each byte changed is refused or asks for more, never a frame.
    for (std::size_t n = 0; n < bytes.size(); ++n)
      EXPECT_EQ(sdh::decodeFrame(bytes.data(), n, response, true).status, sdh::DecodeStatus::NeedMore) << n;
    for (std::size_t i = 0; i < bytes.size(); ++i)
      for (int flip = 1; flip < 256; flip += 37) {
        auto bad = bytes;
        bad[i] ^= static_cast<std::uint8_t>(flip);
        EXPECT_NE(sdh::decodeFrame(bad.data(), bad.size(), response, true).status,
                  sdh::DecodeStatus::Complete)
            << "byte " << i << " ^ " << flip;
      }
  }
  // A query carries no values: code, nbytes 1 + CRC, nparam 0.
  const auto q = sdh::encodeRequest(sdh::binary::kState, std::nullopt, false);
  EXPECT_EQ(q, (std::vector<std::uint8_t>{132, 1, 0}));
  const auto d = sdh::decodeFrame(q.data(), q.size(), false, false);
  ASSERT_EQ(d.status, sdh::DecodeStatus::Complete);
  EXPECT_FALSE(d.frame.values);
}

TEST(SdhProtocol, RepliesParseAsTheFirmwareWritesThem) {
  auto r = sdh::parseReply("POS=1.500,-2,3e1\r\n");
  ASSERT_EQ(r.kind, sdh::Reply::Kind::Values);
  EXPECT_EQ(r.name, "POS");
  ASSERT_TRUE(r.values);
  EXPECT_EQ(*r.values, (std::vector<double>{1.5, -2.0, 30.0}));
  r = sdh::parseReply("P(3)=     -40.000");
  ASSERT_EQ(r.kind, sdh::Reply::Kind::Values);
  EXPECT_EQ(r.axis, 3);
  EXPECT_EQ(r.values->at(0), -40.0);
  r = sdh::parseReply("E29\r\n");
  ASSERT_EQ(r.kind, sdh::Reply::Kind::Error);
  EXPECT_EQ(r.error_code, 29);
  EXPECT_EQ(sdh::errorName(r.error_code), "over_temperature");
  EXPECT_EQ(sdh::parseReply("@Enter m").kind, sdh::Reply::Kind::Debug);
  EXPECT_EQ(sdh::parseReply(" \r\n").kind, sdh::Reply::Kind::Empty);
  r = sdh::parseReply("VER=0.0.3.3");
  ASSERT_EQ(r.kind, sdh::Reply::Kind::Values);
  EXPECT_EQ(r.text, "0.0.3.3");
  EXPECT_FALSE(r.values);  // not numbers: the text is kept
  EXPECT_FALSE(sdh::parseReply("POS=1,nan,2").values);
  EXPECT_FALSE(sdh::parseReply("POS=1,,2").values);
  for (const char* bad : {"pos=1", "=1", "P(9)=1", "P(1=2", "3POS=1", "EX29", "P(-1)=0"})
    EXPECT_EQ(sdh::parseReply(bad).kind, sdh::Reply::Kind::Malformed) << bad;
}

TEST(SdhProtocol, CommandsAndRepliesRoundTripThroughTheOtherSidesParser) {
  const std::vector<double> v{0.0, -12.25, 33.5, 90.0, -90.0, 1e-3, 45.125};
  std::string error;
  auto c = sdh::parseCommand(sdh::formatSetAll("p", v), &error);
  ASSERT_TRUE(c) << error;
  EXPECT_EQ(c->name, "p");
  EXPECT_TRUE(c->assignment);
  EXPECT_EQ(c->values, v);  // all exact in %.3f
  c = sdh::parseCommand(sdh::formatSetAxis("v", 4, -7.5), &error);
  ASSERT_TRUE(c) << error;
  EXPECT_EQ(c->axis, 4);
  EXPECT_EQ(c->values, std::vector<double>{-7.5});
  c = sdh::parseCommand(sdh::formatAxisQuery("state", 6), &error);
  ASSERT_TRUE(c);
  EXPECT_FALSE(c->assignment);
  EXPECT_EQ(c->axis, 6);
  const auto r = sdh::parseReply(sdh::formatValuesReply("tpap", std::nullopt, v));
  ASSERT_EQ(r.kind, sdh::Reply::Kind::Values);
  EXPECT_EQ(r.name, "TPAP");
  EXPECT_EQ(*r.values, v);
  EXPECT_FALSE(sdh::parseCommand("\r", &error));
  EXPECT_TRUE(error.empty());  // a blank line is no command and no error
  for (const char* bad : {"P=1", "p=1,x", "p(7)", "p(2", "p=1e999", "p = ,"}) {
    error.clear();
    EXPECT_FALSE(sdh::parseCommand(bad, &error)) << bad;
    EXPECT_FALSE(error.empty()) << bad;
  }
}

// Random bytes and mutated valid input through every parser: no crash, no read past the input (ASan), and
// whatever decodes as a frame re-encodes to the same bytes.
TEST(SdhProtocol, RandomAndMutatedInputNeverCrashesAParser) {
  std::mt19937 rng(11);
  const std::vector<std::string> seeds{"POS=1.000,2.000,3.000,4.000,5.000,6.000,7.000\r\n",
                                       "E29\r\n",
                                       "p(3)=  12.500\r\n",
                                       "VER=0.0.3.3\r\n",
                                       "@debug\r\n",
                                       "m\r\n"};
  sdh::AxisValues v{1, 2, 3, 4, 5, 6, 7};
  const auto frame = sdh::encodeResponse(sdh::binary::kPos, 0, v, true);
  int complete = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    std::vector<std::uint8_t> bytes;
    if (trial % 3 == 0) {
      bytes.resize(rng() % 48);
      for (auto& b : bytes) b = static_cast<std::uint8_t>(rng());
    } else {
      const std::string& s = seeds[rng() % seeds.size()];
      bytes = trial % 3 == 1 ? std::vector<std::uint8_t>(s.begin(), s.end()) : frame;
      const int edits = 1 + static_cast<int>(rng() % 4);
      for (int e = 0; e < edits && !bytes.empty(); ++e) {
        const std::size_t at = rng() % bytes.size();
        switch (rng() % 3) {
          case 0:
            bytes[at] = static_cast<std::uint8_t>(rng());
            break;
          case 1:
            bytes.erase(bytes.begin() + static_cast<long>(at));
            break;
          default:
            bytes.insert(bytes.begin() + static_cast<long>(at), static_cast<std::uint8_t>(rng()));
        }
      }
    }
    const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    const auto r = sdh::parseReply(text);
    if (r.kind == sdh::Reply::Kind::Values && r.values) {
      for (const double x : *r.values) ASSERT_TRUE(std::isfinite(x));
    }
    std::string error;
    const auto c = sdh::parseCommand(text, &error);
    if (c) {
      for (const double x : c->values) ASSERT_TRUE(std::isfinite(x));
    }
    for (const bool response : {false, true})
      for (const bool crc : {false, true}) {
        const auto d = sdh::decodeFrame(bytes.data(), bytes.size(), response, crc);
        ASSERT_LE(d.consumed, bytes.size());
        if (d.status != sdh::DecodeStatus::Complete) continue;
        ++complete;
        const auto again = response ? sdh::encodeResponse(d.frame.code, d.frame.status, *d.frame.values, crc)
                                    : sdh::encodeRequest(d.frame.code, d.frame.values, crc);
        // NaN payloads compare unequal as floats but re-encode to the same bits.
        ASSERT_EQ(std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + static_cast<long>(d.consumed)),
                  again);
      }
  }
  EXPECT_GT(complete, 0);  // the mutations left some frames whole
}

// The emulated axis runs a trapezoidal profile: from rest to rest over d at speed v and acceleration a it
// arrives after d / v + v / a (d ≥ v² / a), or 2 √(d / a) for a short move (a triangle).
TEST(SdhEmulator, AnAxisArrivesWhenTheTrapezoidalProfileSays) {
  struct Case {
    int axis;
    double d, v;
  };
  for (const Case c : {Case{1, 40.0, 50.0}, Case{0, 30.0, 80.0}, Case{2, 0.5, 100.0}, Case{5, -60.0, 25.0}}) {
    SdhEmulator e;
    e.handleLine("power=1,1,1,1,1,1,1");
    std::vector<double> speed(7, 0.0), target(7, 0.0);
    speed[c.axis] = c.v;
    target[c.axis] = c.d;
    ASSERT_EQ(e.handleLine(sdh::formatSetAll("v", speed)).substr(0, 2), "V=");
    e.handleLine(sdh::formatSetAll("p", target));
    const auto m = sdh::parseReply(e.handleLine("m"));
    ASSERT_TRUE(m.values);
    EXPECT_NEAR(m.values->at(0), std::abs(c.d) / c.v, 1e-3);  // M=: the move's duration at speed
    const double a = SdhEmulator::kMaxAcceleration[c.axis], d = std::abs(c.d);
    const double expected = d >= c.v * c.v / a ? d / c.v + c.v / a : 2.0 * std::sqrt(d / a);
    const double dt = 1e-4;
    double t = 0.0;
    while (e.axisState(c.axis) == sdh::AxisState::Positioning && t < 10.0) {
      e.advance(dt);
      t += dt;
    }
    EXPECT_NEAR(t, expected, 2e-4) << "axis " << c.axis;
    EXPECT_EQ(e.positions()[c.axis], c.d);
    EXPECT_EQ(e.axisState(c.axis), sdh::AxisState::Idle);
  }
}

TEST(SdhEmulator, LimitsBlocksAndFaultsBehaveAsTheHandsDo) {
  SdhEmulatorOptions o;
  o.blocks.push_back(parseAxisBlock("3:25"));
  o.faults.push_back(parseSdhFault("stall:axis=5,move=2,after=0.05"));
  o.faults.push_back(parseSdhFault("over_temperature:move=3"));
  SdhEmulator e(o);
  // Powered off, nothing moves.
  e.handleLine("v=50,50,50,50,50,50,50");
  e.handleLine("p=0,120,10,40,10,-10,10");
  EXPECT_EQ(sdh::parseReply(e.handleLine("p")).values->at(1), 90.0);  // beyond the joint limit: clamped
  e.handleLine("m");
  e.advance(0.5);
  EXPECT_EQ(e.positions()[2], 0.0);
  EXPECT_EQ(e.axisState(2), sdh::AxisState::Disabled);
  // Powered: axis 3 stops at its block, axis 5 stalls 0.05 s into the move and stays "positioning".
  e.handleLine("power=1,1,1,1,1,1,1");
  e.handleLine("m");
  for (int i = 0; i < 3000; ++i) e.advance(1e-3);
  EXPECT_EQ(e.positions()[3], 25.0);
  EXPECT_EQ(e.axisState(3), sdh::AxisState::BlockedForward);
  EXPECT_EQ(e.positions()[2], 10.0);
  EXPECT_EQ(e.axisState(5), sdh::AxisState::Positioning);
  EXPECT_GT(e.positions()[5], -10.0);
  EXPECT_LT(e.positions()[5], 0.0);
  // A negative velocity is refused in the pose controller.
  EXPECT_EQ(sdh::parseReply(e.handleLine("v(1)=-5")).kind, sdh::Reply::Kind::Error);
  // The third move overheats the motors: axes off, motion refused with E29, temperatures high.
  e.handleLine("stop");
  e.handleLine("m");
  e.advance(1e-3);
  EXPECT_EQ(e.axisState(1), sdh::AxisState::Disabled);
  EXPECT_EQ(e.handleLine("m"), "E29\r\n");
  EXPECT_EQ(e.handleLine("power=1,1,1,1,1,1,1"), "E29\r\n");
  EXPECT_GT(sdh::parseReply(e.handleLine("temp")).values->at(0), 70.0);
}

TEST(SdhEmulator, FaultAndBlockSpecificationsSayWhatIsWrong) {
  const auto f = parseSdhFault("slow:delay=0.25,move=2,after=1.5");
  EXPECT_EQ(f.kind, SdhFault::Kind::Slow);
  EXPECT_EQ(f.delay_s, 0.25);
  EXPECT_EQ(f.move, 2);
  EXPECT_EQ(f.after_s, 1.5);
  for (const char* bad : {"melt", "stall:axis=7", "stall:axis=1.5", "drop:after=-1", "slow:delay=0",
                          "garble:when=1", "stall:axis"}) {
    try {
      parseSdhFault(bad);
      ADD_FAILURE() << bad;
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find("expected"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(parseAxisBlock("9:10"), InvalidArgument);
  EXPECT_THROW(parseAxisBlock("1:ten"), InvalidArgument);
  EXPECT_THROW(parseAxisBlock("110"), InvalidArgument);
}

}  // namespace
