#include "tipgrasp/apps/http_service.hpp"

#include <httplib.h>

#include <algorithm>
#include <thread>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp::apps {

struct HttpService::Impl {
  Impl(const GraspService& s, HttpServiceOptions o) : service(s), options(std::move(o)) {}
  const GraspService& service;
  HttpServiceOptions options;
  httplib::Server server;
  int port = -1;
};

HttpService::HttpService(const GraspService& service, HttpServiceOptions options)
    : impl_(std::make_unique<Impl>(service, std::move(options))) {
  auto& s = impl_->server;
  const int threads = impl_->options.threads > 0
                          ? impl_->options.threads
                          : std::max(8, static_cast<int>(std::thread::hardware_concurrency()));
  s.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<std::size_t>(threads)); };
  s.set_payload_max_length(impl_->options.max_body_bytes);
  // Replies go out at once (TCP_NODELAY): with Nagle's algorithm a reply written in two parts would wait
  // for the client's delayed ACK (bench/results/2026-12-24-service-throughput).
  s.set_tcp_nodelay(true);
  s.set_read_timeout(impl_->options.read_timeout_s, 0);
  const auto answer = [this](const httplib::Request& req, httplib::Response& res) {
    const auto reply = impl_->service.handle(req.method, req.path, req.body);
    res.status = reply.status;
    res.set_content(reply.body.dump(), "application/json");
  };
  for (const char* path : {"/health", "/objects", "/plan", "/execute", "/record"}) {
    s.Get(path, answer);
    s.Post(path, answer);
  }
  // Anything else (another path, another method; httplib's own 4xx) gets a JSON body; the service's own
  // replies (they have a body) are left as they are.
  const httplib::Server::HandlerWithResponse on_error = [this](const httplib::Request& req,
                                                               httplib::Response& res) {
    if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
    if (res.status == 413) {
      res.set_content(Json{{"error", "the body is larger than the service takes (" +
                                         std::to_string(impl_->options.max_body_bytes) + " bytes)"}}
                          .dump(),
                      "application/json");
      return httplib::Server::HandlerResponse::Handled;
    }
    if (res.status == 404) {  // not routed: the service names its endpoints (404) or the method (405)
      const auto reply = impl_->service.handle(req.method, req.path, "");
      res.status = reply.status == 200 ? 404 : reply.status;
      res.set_content(reply.body.dump(), "application/json");
    } else {
      res.set_content(Json{{"error", "HTTP " + std::to_string(res.status)}}.dump(), "application/json");
    }
    return httplib::Server::HandlerResponse::Handled;
  };
  s.set_error_handler(on_error);
  s.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
    res.status = 500;
    res.set_content(Json{{"error", "internal error"}}.dump(), "application/json");
  });
  const auto& o = impl_->options;
  impl_->port = o.port == 0 ? s.bind_to_any_port(o.host) : (s.bind_to_port(o.host, o.port) ? o.port : -1);
  if (impl_->port < 0)
    throw FileError(describeMismatch("tipgrasp serve --listen", "an address and port free to listen on",
                                     o.host + ":" + std::to_string(o.port)));
}

HttpService::~HttpService() = default;

int HttpService::port() const {
  return impl_->port;
}

bool HttpService::run() {
  return impl_->server.listen_after_bind();
}

void HttpService::stop() {
  impl_->server.stop();
}

}  // namespace tipgrasp::apps
