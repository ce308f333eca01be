// serveSdh: the emulator in real time on a byte stream (sdh_emulator.hpp).
#include <chrono>
#include <deque>

#include "tipgrasp/robot_io/sdh_emulator.hpp"

namespace tipgrasp::robot_io {
namespace {

using Clock = std::chrono::steady_clock;

struct PendingReply {
  Clock::time_point due;
  std::string bytes;
};

// Answers every complete command at the front of `in` (ASCII lines and binary frames), queueing the
// replies; leaves an incomplete one.
void answerInput(SdhEmulator& emulator, std::string& in, std::deque<PendingReply>& pending,
                 Clock::time_point now) {
  const auto due =
      now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(emulator.replyDelay()));
  while (!in.empty()) {
    const auto first = static_cast<unsigned char>(in.front());
    if (first >= 128) {
      const auto d = sdh::decodeFrame(reinterpret_cast<const std::uint8_t*>(in.data()), in.size(), false,
                                      emulator.options().binary_crc);
      if (d.status == sdh::DecodeStatus::NeedMore) return;
      if (d.status == sdh::DecodeStatus::Invalid) {
        in.erase(0, 1);  // resynchronise on the next byte
        continue;
      }
      const auto reply = emulator.handleBinary(d.frame);
      in.erase(0, d.consumed);
      pending.push_back({due, std::string(reply.begin(), reply.end())});
      continue;
    }
    const auto newline = in.find('\n');
    if (newline == std::string::npos) {
      if (in.size() > 4096) in.clear();  // no line is this long: noise
      return;
    }
    std::string reply = emulator.handleLine(std::string_view(in).substr(0, newline));
    in.erase(0, newline + 1);
    if (!reply.empty()) pending.push_back({due, std::move(reply)});
  }
}

}  // namespace

std::string serveSdh(SdhEmulator& emulator, ByteStream& stream, const std::atomic<bool>& stop,
                     bool close_on_drop) {
  std::string in;
  std::deque<PendingReply> pending;
  auto last = Clock::now();
  char buf[512];
  while (!stop.load()) {
    std::size_t n = 0;
    try {
      n = stream.read(buf, sizeof buf, 0.001);
    } catch (const LinkError&) {
      return "closed";
    }
    const auto now = Clock::now();
    emulator.advance(std::chrono::duration<double>(now - last).count());
    last = now;
    if (emulator.dropped()) {
      if (close_on_drop) return "dropped";
      in.clear();
      pending.clear();
      continue;
    }
    in.append(buf, n);
    answerInput(emulator, in, pending, now);
    while (!pending.empty() && pending.front().due <= Clock::now()) {
      try {
        stream.write(pending.front().bytes, 1.0);
      } catch (const LinkError&) {
        return "closed";
      }
      pending.pop_front();
    }
  }
  return "stopped";
}

}  // namespace tipgrasp::robot_io
