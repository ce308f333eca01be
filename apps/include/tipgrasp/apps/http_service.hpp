#pragma once
/// The grasp service on HTTP/1.1 (cpp-httplib; docs/service.md): GET /health, GET /objects, POST /plan,
/// POST /execute, POST /record, JSON in and out. Each connection is served by a pool thread; a request runs
/// to its own time budget and is answered with its status.

#include <memory>
#include <string>

#include "tipgrasp/apps/grasp_service.hpp"

namespace tipgrasp::apps {

struct HttpServiceOptions {
  /// Address to listen on (default loopback only: the service has no authentication).
  std::string host = "127.0.0.1";
  /// Port (0: any free one; port() tells which).
  int port = 8080;
  /// Connections served at once (0: max(8, cores)); more wait in the queue.
  int threads = 0;
  /// The largest request body, bytes (default 256 MiB: an inline cloud of a few million points).
  std::size_t max_body_bytes = std::size_t{256} << 20;
  /// A client silent this long while sending its request is dropped, s.
  int read_timeout_s = 30;
};

class HttpService {
 public:
  /// Binds the socket; throws FileError if it cannot (the address in use, a bad host).
  HttpService(const GraspService& service, HttpServiceOptions options);
  ~HttpService();
  HttpService(const HttpService&) = delete;
  HttpService& operator=(const HttpService&) = delete;

  /// The port it is bound to.
  int port() const;
  /// Serves until stop(); returns false if serving failed.
  bool run();
  /// Stops serving (from any thread): run() returns once the requests in progress are answered.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tipgrasp::apps
