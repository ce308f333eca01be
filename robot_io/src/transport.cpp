#include "tipgrasp/robot_io/transport.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>

namespace tipgrasp::robot_io {
namespace {

using Clock = std::chrono::steady_clock;

std::string osError(const std::string& what) {
  return what + ": " + std::strerror(errno);
}

int toMilliseconds(double seconds) {
  if (!(seconds > 0.0)) return 0;
  return static_cast<int>(std::min(std::ceil(seconds * 1000.0), 3.6e6));
}

double secondsLeft(Clock::time_point deadline) {
  return std::chrono::duration<double>(deadline - Clock::now()).count();
}

// Waits for `events` on fd; false on a time-out. Retries on EINTR.
bool waitFor(int fd, short events, double timeout_s, const std::string& what) {
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(std::max(timeout_s, 0.0)));
  while (true) {
    pollfd p{fd, events, 0};
    const int n = ::poll(&p, 1, toMilliseconds(secondsLeft(deadline)));
    if (n > 0) return true;
    if (n == 0) return false;
    if (errno != EINTR) throw LinkError(osError(what + ": poll"));
  }
}

void setNonBlocking(int fd) {
  const int flags = ::fcntl(fd, F_GETFL, 0);
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) < 0) throw LinkError(osError("fcntl O_NONBLOCK"));
}

// "[::1]" → "::1".
std::string bareHost(const std::string& host) {
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') return host.substr(1, host.size() - 2);
  return host;
}

struct AddrInfo {
  addrinfo* list = nullptr;
  ~AddrInfo() {
    if (list) ::freeaddrinfo(list);
  }
};

void resolve(AddrInfo& out, const std::string& host, int port, int socktype, bool passive) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = socktype;
  hints.ai_flags = AI_NUMERICSERV | (passive ? AI_PASSIVE : 0);
  const std::string service = std::to_string(port), name = bareHost(host);
  const int rc = ::getaddrinfo(name.empty() ? nullptr : name.c_str(), service.c_str(), &hints, &out.list);
  if (rc != 0 || !out.list)
    throw LinkError("cannot resolve '" + host + "' port " + service + ": " + ::gai_strerror(rc));
}

int boundPort(int fd) {
  sockaddr_storage a{};
  socklen_t n = sizeof a;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n) < 0) throw LinkError(osError("getsockname"));
  if (a.ss_family == AF_INET6) return ntohs(reinterpret_cast<sockaddr_in6*>(&a)->sin6_port);
  return ntohs(reinterpret_cast<sockaddr_in*>(&a)->sin_port);
}

// A socket of `socktype` bound to host:port (the first address that binds).
int bindSocket(const std::string& host, int port, int socktype, const std::string& what) {
  AddrInfo ai;
  resolve(ai, host, port, socktype, true);
  std::string last = "no address";
  for (addrinfo* a = ai.list; a; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) {
      last = osError("socket");
      continue;
    }
    const int one = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (::bind(fd, a->ai_addr, a->ai_addrlen) == 0) return fd;
    last = osError("bind");
    ::close(fd);
  }
  throw LinkError(what + " " + host + ":" + std::to_string(port) + ": " + last);
}

int parsePortNumber(const std::string& s, const std::string& what, const std::string& text, bool allow_zero) {
  int port = -1;
  if (!s.empty() && s.size() <= 5 && s.find_first_not_of("0123456789") == std::string::npos)
    port = std::stoi(s);
  if (port < (allow_zero ? 0 : 1) || port > 65535)
    throw InvalidArgument(describeMismatch(what, "a port 1..65535", "'" + s + "' in '" + text + "'"));
  return port;
}

}  // namespace

PortSpec parsePortSpec(const std::string& text, const std::string& what) {
  const std::string expected = "tcp://HOST[:PORT], serial:/dev/... or udp://ADDRESS:PORT";
  PortSpec spec;
  spec.text = text;
  if (text.rfind("serial:", 0) == 0) {
    spec.kind = PortSpec::Kind::Serial;
    spec.path = text.substr(7);
    if (spec.path.empty() || spec.path.front() != '/')
      throw InvalidArgument(
          describeMismatch(what, "serial: followed by a device path (/dev/...)", "'" + text + "'"));
    return spec;
  }
  std::string rest;
  if (text.rfind("tcp://", 0) == 0) {
    spec.kind = PortSpec::Kind::Tcp;
    rest = text.substr(6);
  } else if (text.rfind("udp://", 0) == 0) {
    spec.kind = PortSpec::Kind::Udp;
    rest = text.substr(6);
  } else {
    throw InvalidArgument(describeMismatch(what, expected, "'" + text + "'"));
  }
  std::string port;
  if (!rest.empty() && rest.front() == '[') {  // [v6]:port
    const auto close = rest.find(']');
    if (close == std::string::npos) throw InvalidArgument(describeMismatch(what, expected, "'" + text + "'"));
    spec.host = rest.substr(0, close + 1);
    if (close + 1 < rest.size()) {
      if (rest[close + 1] != ':') throw InvalidArgument(describeMismatch(what, expected, "'" + text + "'"));
      port = rest.substr(close + 2);
    }
  } else {
    const auto colon = rest.rfind(':');
    spec.host = rest.substr(0, colon);
    if (colon != std::string::npos) port = rest.substr(colon + 1);
  }
  if (spec.host.empty() || spec.host.find('/') != std::string::npos)
    throw InvalidArgument(
        describeMismatch(what, expected + " with a host named (no default hand address)", "'" + text + "'"));
  if (port.empty() && spec.kind == PortSpec::Kind::Udp)
    throw InvalidArgument(describeMismatch(what, "udp://ADDRESS:PORT with the port", "'" + text + "'"));
  spec.port = port.empty() ? 23 : parsePortNumber(port, what, text, spec.kind == PortSpec::Kind::Udp);
  return spec;
}

FdStream::FdStream(int fd, std::string description) : fd_(fd), description_(std::move(description)) {
  setNonBlocking(fd_);
}

FdStream::~FdStream() {
  if (fd_ >= 0) ::close(fd_);
}

void FdStream::write(std::string_view bytes, double timeout_s) {
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(std::max(timeout_s, 0.0)));
  while (!bytes.empty()) {
    const ssize_t n = ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL);
    const bool not_socket = n < 0 && errno == ENOTSOCK;
    const ssize_t m = not_socket ? ::write(fd_, bytes.data(), bytes.size()) : n;
    if (m > 0) {
      bytes.remove_prefix(static_cast<std::size_t>(m));
      continue;
    }
    if (m < 0 && errno == EINTR) continue;
    if (m < 0 && errno != EAGAIN && errno != EWOULDBLOCK) throw LinkError(osError(description_ + ": write"));
    if (!waitFor(fd_, POLLOUT, secondsLeft(deadline), description_))
      throw LinkError(description_ + ": write timed out after " + std::to_string(timeout_s) + " s");
  }
}

std::size_t FdStream::read(char* out, std::size_t capacity, double timeout_s) {
  if (capacity == 0) return 0;
  if (!waitFor(fd_, POLLIN, timeout_s, description_)) return 0;
  while (true) {
    const ssize_t n = ::read(fd_, out, capacity);
    if (n > 0) return static_cast<std::size_t>(n);
    if (n == 0) throw LinkError(description_ + ": closed by the peer");
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return 0;
    if (errno == EIO) throw LinkError(description_ + ": hung up (EIO)");
    throw LinkError(osError(description_ + ": read"));
  }
}

std::unique_ptr<ByteStream> connectTcp(const std::string& host, int port, double timeout_s) {
  const std::string where = "tcp://" + host + ":" + std::to_string(port);
  AddrInfo ai;
  resolve(ai, host, port, SOCK_STREAM, false);
  std::string last = "no address";
  for (addrinfo* a = ai.list; a; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC | SOCK_NONBLOCK, a->ai_protocol);
    if (fd < 0) continue;
    int rc = ::connect(fd, a->ai_addr, a->ai_addrlen);
    if (rc < 0 && errno == EINPROGRESS && waitFor(fd, POLLOUT, timeout_s, where)) {
      int err = 0;
      socklen_t len = sizeof err;
      ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
      errno = err;
      rc = err == 0 ? 0 : -1;
    } else if (rc < 0 && errno == EINPROGRESS) {
      errno = ETIMEDOUT;
    }
    if (rc == 0) {
      const int one = 1;
      ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
      return std::make_unique<FdStream>(fd, where);
    }
    last = std::strerror(errno);
    ::close(fd);
  }
  throw LinkError("cannot connect to " + where + ": " + last);
}

std::unique_ptr<ByteStream> openSerial(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw LinkError(osError("cannot open serial:" + path));
  termios t{};
  if (::tcgetattr(fd, &t) < 0) {
    const std::string e = osError("serial:" + path + ": not a terminal (tcgetattr)");
    ::close(fd);
    throw LinkError(e);
  }
  ::cfmakeraw(&t);
  t.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CSIZE | CRTSCTS);
  t.c_cflag |= CS8 | CLOCAL | CREAD;
  t.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  ::cfsetispeed(&t, B115200);
  ::cfsetospeed(&t, B115200);
  if (::tcsetattr(fd, TCSANOW, &t) < 0) {
    const std::string e = osError("serial:" + path + ": tcsetattr 115200 8N1");
    ::close(fd);
    throw LinkError(e);
  }
  ::tcflush(fd, TCIOFLUSH);
  return std::make_unique<FdStream>(fd, "serial:" + path);
}

std::unique_ptr<ByteStream> openStream(const PortSpec& spec, double timeout_s) {
  switch (spec.kind) {
    case PortSpec::Kind::Tcp:
      return connectTcp(spec.host, spec.port, timeout_s);
    case PortSpec::Kind::Serial:
      return openSerial(spec.path);
    case PortSpec::Kind::Udp:
      break;
  }
  throw InvalidArgument(describeMismatch("openStream", "a tcp:// or serial: port", "'" + spec.text + "'"));
}

TcpListener::TcpListener(const std::string& host, int port) : host_(host) {
  fd_ = bindSocket(host, port, SOCK_STREAM, "cannot listen on tcp://");
  if (::listen(fd_, 4) < 0) {
    const std::string e = osError("listen");
    ::close(fd_);
    throw LinkError(e);
  }
  setNonBlocking(fd_);
  port_ = boundPort(fd_);
}

TcpListener::~TcpListener() {
  if (fd_ >= 0) ::close(fd_);
}

std::string TcpListener::address() const {
  return "tcp://" + host_ + ":" + std::to_string(port_);
}

std::unique_ptr<ByteStream> TcpListener::accept(double timeout_s) {
  if (!waitFor(fd_, POLLIN, timeout_s, address())) return nullptr;
  const int fd = ::accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC);
  if (fd < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return nullptr;
    throw LinkError(osError(address() + ": accept"));
  }
  const int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  return std::make_unique<FdStream>(fd, address() + " (accepted)");
}

PseudoTerminal::PseudoTerminal() {
  master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (master_ < 0) throw LinkError(osError("posix_openpt"));
  char name[128];
  if (::grantpt(master_) < 0 || ::unlockpt(master_) < 0 || ::ptsname_r(master_, name, sizeof name) != 0) {
    const std::string e = osError("grantpt/unlockpt/ptsname");
    ::close(master_);
    throw LinkError(e);
  }
  slave_path_ = name;
  slave_keep_ = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (slave_keep_ < 0) {
    const std::string e = osError("open " + slave_path_);
    ::close(master_);
    throw LinkError(e);
  }
  termios t{};  // raw on both sides: no echo, no line discipline
  if (::tcgetattr(slave_keep_, &t) == 0) {
    ::cfmakeraw(&t);
    ::tcsetattr(slave_keep_, TCSANOW, &t);
  }
}

PseudoTerminal::~PseudoTerminal() {
  if (master_ >= 0) ::close(master_);
  if (slave_keep_ >= 0) ::close(slave_keep_);
}

std::unique_ptr<ByteStream> PseudoTerminal::takeMaster() {
  if (master_ < 0) throw LinkError("the pseudo-terminal's master was already taken");
  const int fd = master_;
  master_ = -1;
  return std::make_unique<FdStream>(fd, "pty master of " + slave_path_);
}

UdpSocket::UdpSocket(const std::string& host, int port)
    : host_(host), peer_(std::make_unique<sockaddr_storage>()) {
  fd_ = bindSocket(host, port, SOCK_DGRAM, "cannot bind udp://");
  setNonBlocking(fd_);
  port_ = boundPort(fd_);
}

UdpSocket::~UdpSocket() {
  if (fd_ >= 0) ::close(fd_);
}

std::string UdpSocket::address() const {
  return "udp://" + host_ + ":" + std::to_string(port_);
}

void UdpSocket::setPeer(const std::string& host, int port) {
  AddrInfo ai;
  resolve(ai, host, port, SOCK_DGRAM, false);
  std::memcpy(peer_.get(), ai.list->ai_addr, ai.list->ai_addrlen);
  peer_length_ = static_cast<unsigned>(ai.list->ai_addrlen);
  has_peer_ = true;
}

std::size_t UdpSocket::receive(char* out, std::size_t capacity, double timeout_s) {
  if (!waitFor(fd_, POLLIN, timeout_s, address())) return 0;
  sockaddr_storage from{};
  socklen_t n = sizeof from;
  const ssize_t got = ::recvfrom(fd_, out, capacity, MSG_TRUNC, reinterpret_cast<sockaddr*>(&from), &n);
  if (got < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return 0;
    throw LinkError(osError(address() + ": recvfrom"));
  }
  std::memcpy(peer_.get(), &from, n);
  peer_length_ = n;
  has_peer_ = true;
  return std::min(static_cast<std::size_t>(got), capacity);
}

void UdpSocket::send(std::string_view datagram) {
  if (!has_peer_) throw LinkError(address() + ": no peer to send to (no datagram received yet)");
  const ssize_t n = ::sendto(fd_, datagram.data(), datagram.size(), MSG_NOSIGNAL,
                             reinterpret_cast<const sockaddr*>(peer_.get()), peer_length_);
  if (n < 0) throw LinkError(osError(address() + ": sendto"));
}

}  // namespace tipgrasp::robot_io
