// `tipgrasp serve`: the grasp service on HTTP (docs/service.md) until SIGINT or SIGTERM.
#include <pthread.h>
#include <signal.h>

#include <iostream>
#include <memory>
#include <thread>

#include "cell_commands.hpp"
#include "tipgrasp/apps/grasp_service.hpp"
#include "tipgrasp/apps/http_service.hpp"
#include "tipgrasp/core/error.hpp"

namespace tipgrasp::apps::commands {
namespace {

// "HOST:PORT" (or ":PORT", "PORT": the loopback address).
void parseListen(const std::string& text, HttpServiceOptions& o) {
  const auto colon = text.rfind(':');
  const std::string host = colon == std::string::npos ? "" : text.substr(0, colon);
  const std::string port = colon == std::string::npos ? text : text.substr(colon + 1);
  std::size_t used = 0;
  int p = -1;
  try {
    p = std::stoi(port, &used);
  } catch (const std::exception&) {
  }
  if (port.empty() || used != port.size() || p < 0 || p > 65535)
    throw InvalidArgument(describeMismatch(
        "serve --listen", "HOST:PORT with a port in 0..65535 (0: any free)", "'" + text + "'"));
  if (!host.empty()) o.host = host;
  o.port = p;
}

}  // namespace

Command addServe(CLI::App& app) {
  struct Args {
    std::string listen = "127.0.0.1:8080";
    GraspServiceOptions service;
    HttpServiceOptions http;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "serve", "Serve plans, executions and records over HTTP + JSON until Ctrl-C (docs/service.md)");
  cmd->add_option("--listen", a->listen, "HOST:PORT to listen on (port 0: any free one, printed)")
      ->capture_default_str();
  cmd->add_option("--memory", a->service.memory,
                  "Memory database: heuristics forest and rstar, and where record stores");
  cmd->add_option("--hand", a->service.hand, "Hand of requests that name none")->capture_default_str();
  cmd->add_option("--cell", a->service.cell, "Cell file of execute (default: the bundled KR5 cell)");
  cmd->add_option("--cache", a->service.cache_dir, "Cache folder for the kd-tree and HFTS files")
      ->capture_default_str();
  cmd->add_option("--preload", a->service.preload,
                  "Catalog objects loaded before the first request, comma-separated ('none'; default the "
                  "paper's six)")
      ->delimiter(',');
  cmd->add_option("--max-budget", a->service.max_budget_s, "Largest time budget of a request, s")
      ->capture_default_str();
  cmd->add_option("--connections", a->http.threads, "Connections served at once (0: max(8, cores))")
      ->capture_default_str();
  return {cmd, [a] {
            parseListen(a->listen, a->http);
            if (a->service.preload == std::vector<std::string>{"none"}) a->service.preload.clear();
            // SIGINT and SIGTERM are taken by a thread that stops the server (blocked before any other
            // thread starts, so that every thread inherits the mask).
            sigset_t stop_signals;
            sigemptyset(&stop_signals);
            sigaddset(&stop_signals, SIGINT);
            sigaddset(&stop_signals, SIGTERM);
            pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
            const GraspService service(a->service);
            HttpService http(service, a->http);
            std::thread stopper([&] {
              int sig = 0;
              sigwait(&stop_signals, &sig);
              http.stop();
            });
            std::cerr << "tipgrasp serve: listening on http://" << a->http.host << ":" << http.port()
                      << " (GET /health, GET /objects, POST /plan, POST /execute, POST /record)" << std::endl;
            const bool served = http.run();
            pthread_kill(stopper.native_handle(), SIGTERM);  // if run() ended by itself
            stopper.join();
            std::cerr << "tipgrasp serve: stopped" << std::endl;
            return served ? 0 : 3;
          }};
}

}  // namespace tipgrasp::apps::commands
