// A client of `tipgrasp serve` (docs/service.md): asks for N grasps of a catalog object and prints each
// grasp's Q1 and hand configuration. Usage: service_client [HOST] [PORT] [OBJECT] [N]
#include <httplib.h>

#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

int main(int argc, char** argv) {
  const std::string host = argc > 1 ? argv[1] : "127.0.0.1";
  const int port = argc > 2 ? std::atoi(argv[2]) : 8080;
  const nlohmann::json request{{"object", argc > 3 ? argv[3] : "box"},
                               {"grasps", argc > 4 ? std::atoi(argv[4]) : 10}};
  httplib::Client service(host, port);
  service.set_read_timeout(60, 0);
  const auto reply = service.Post("/plan", request.dump(), "application/json");
  if (!reply) {
    std::cerr << "no reply from " << host << ":" << port << ": " << httplib::to_string(reply.error()) << "\n";
    return 2;
  }
  const auto body = nlohmann::json::parse(reply->body);
  if (reply->status != 200) {
    std::cerr << "HTTP " << reply->status << ": " << body.value("error", "") << "\n";
    return 1;
  }
  std::cout << body["status"].get<std::string>() << ": " << body["grasps"].size() << " grasps in "
            << body["time_s"].get<double>() << " s\n";
  for (const auto& grasp : body["grasps"])
    std::cout << "Q1 " << grasp["q1"].get<double>() << "  q " << grasp["q"].dump() << "\n";
  return 0;
}
