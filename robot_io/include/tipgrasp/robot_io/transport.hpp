#pragma once
/// The links the drivers talk over: byte streams (a serial port set up with termios, a TCP connection, a
/// pseudo-terminal's master side) and UDP datagrams, with every wait bounded by a timeout. Port names as
/// the commands take them: "tcp://HOST:PORT" (PORT defaults to 23, the SDH's), "serial:/dev/ttyUSB0",
/// "udp://ADDRESS:PORT". Times in seconds.

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "tipgrasp/core/error.hpp"

struct sockaddr_storage;

namespace tipgrasp::robot_io {

/// A link failed: the peer closed it, the OS refused (connection refused, no such device), or a write
/// could not finish in time. A read that times out is not an error (it returns nothing).
class LinkError : public Error {
 public:
  using Error::Error;
};

struct PortSpec {
  enum class Kind { Tcp, Serial, Udp };
  Kind kind = Kind::Tcp;
  std::string host;  ///< Tcp, Udp: a name or a numeric address ("[::1]" written with brackets)
  int port = 0;      ///< Tcp, Udp: 1..65535 (0 only where a listener picks one)
  std::string path;  ///< Serial: the device
  std::string text;  ///< as given
};
/// Parses a port name; throws InvalidArgument "<what>: expected tcp://HOST[:PORT], serial:/dev/... or
/// udp://ADDRESS:PORT, got ..." for anything else. A TCP host must be named (there is no default hand).
PortSpec parsePortSpec(const std::string& text, const std::string& what);

/// A bidirectional byte stream. Not thread-safe: one user at a time.
class ByteStream {
 public:
  virtual ~ByteStream() = default;
  /// "tcp://127.0.0.1:5023", "serial:/dev/pts/3": for messages.
  virtual const std::string& describe() const = 0;
  /// Writes all of `bytes` within `timeout_s`; throws LinkError if the peer closed or time ran out.
  virtual void write(std::string_view bytes, double timeout_s) = 0;
  /// Waits up to `timeout_s` (≥ 0) for data and reads what is there, at most `capacity` bytes; 0 on a
  /// time-out. Throws LinkError if the peer closed the link.
  virtual std::size_t read(char* out, std::size_t capacity, double timeout_s) = 0;
};

/// A stream over a file descriptor it owns (closed on destruction).
class FdStream : public ByteStream {
 public:
  FdStream(int fd, std::string description);
  ~FdStream() override;
  FdStream(const FdStream&) = delete;
  FdStream& operator=(const FdStream&) = delete;
  const std::string& describe() const override { return description_; }
  void write(std::string_view bytes, double timeout_s) override;
  std::size_t read(char* out, std::size_t capacity, double timeout_s) override;
  int fd() const { return fd_; }

 private:
  int fd_;
  std::string description_;
};

/// Connects within `timeout_s` (TCP_NODELAY set: one short command per exchange); throws LinkError.
std::unique_ptr<ByteStream> connectTcp(const std::string& host, int port, double timeout_s);
/// Opens a serial device raw at 115200 baud, 8N1, no flow control; throws LinkError.
std::unique_ptr<ByteStream> openSerial(const std::string& path);
/// connectTcp or openSerial for a Tcp or Serial spec; throws InvalidArgument for Udp.
std::unique_ptr<ByteStream> openStream(const PortSpec& spec, double timeout_s);

/// A listening TCP socket (the emulator's side).
class TcpListener {
 public:
  /// Binds host:port (port 0: the OS picks one); throws LinkError.
  TcpListener(const std::string& host, int port);
  ~TcpListener();
  TcpListener(const TcpListener&) = delete;
  TcpListener& operator=(const TcpListener&) = delete;
  int port() const { return port_; }
  /// "tcp://HOST:PORT" with the bound port.
  std::string address() const;
  /// The next connection within `timeout_s`, or null on a time-out.
  std::unique_ptr<ByteStream> accept(double timeout_s);

 private:
  int fd_ = -1;
  int port_ = 0;
  std::string host_;
};

/// A pseudo-terminal pair: the emulator keeps the master, the client opens slavePath() as a serial port.
/// The pair keeps a descriptor of the slave side open itself, so that a client closing and reopening the
/// port is not a hang-up of the master.
class PseudoTerminal {
 public:
  PseudoTerminal();  ///< throws LinkError
  ~PseudoTerminal();
  PseudoTerminal(const PseudoTerminal&) = delete;
  PseudoTerminal& operator=(const PseudoTerminal&) = delete;
  const std::string& slavePath() const { return slave_path_; }
  /// The master side; the pair keeps ownership of nothing it hands out.
  std::unique_ptr<ByteStream> takeMaster();

 private:
  int master_ = -1, slave_keep_ = -1;
  std::string slave_path_;
};

/// A UDP socket: bound to a local address, receiving datagrams with their sender and answering it.
class UdpSocket {
 public:
  /// Binds host:port (port 0: the OS picks one); throws LinkError.
  UdpSocket(const std::string& host, int port);
  ~UdpSocket();
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;
  int port() const { return port_; }
  /// "udp://HOST:PORT" with the bound port.
  std::string address() const;
  /// Sets where send() goes when no datagram has come yet (the simulator's controller side); throws
  /// LinkError if the host does not resolve.
  void setPeer(const std::string& host, int port);
  /// Waits up to `timeout_s` for a datagram (at most `capacity` bytes, longer ones are cut); its sender
  /// becomes the peer that send() answers. 0 on a time-out.
  std::size_t receive(char* out, std::size_t capacity, double timeout_s);
  /// Sends one datagram to the peer; throws LinkError if there is none or the OS refuses.
  void send(std::string_view datagram);
  bool hasPeer() const { return has_peer_; }

 private:
  int fd_ = -1;
  int port_ = 0;
  std::string host_;
  std::unique_ptr<sockaddr_storage> peer_;
  unsigned peer_length_ = 0;
  bool has_peer_ = false;
};

}  // namespace tipgrasp::robot_io
