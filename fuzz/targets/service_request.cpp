// A request body as `tipgrasp serve` parses it (apps::parsePlanRequest, parseExecuteRequest,
// parseRecordRequest; nothing but RequestError may come out). The first byte chooses the endpoint (its
// value modulo 3: /plan, /execute, /record); the rest is the body.
#include <cmath>

#include "../fuzz_input.hpp"
#include "tipgrasp/apps/service_requests.hpp"

namespace {

using namespace tipgrasp;

// What every parsed request promises: the object named, given as a mesh of finite vertices that its
// triangles index, or as a finite cloud of one normal per point.
void checkObject(const apps::ObjectRequest& o) {
  using Kind = apps::ObjectRequest::Kind;
  if (o.kind == Kind::InlineCloud && (o.points.cols() == 0 || o.normals.cols() != o.points.cols()))
    __builtin_trap();
  if (o.kind == Kind::InlineCloud && (!o.points.allFinite() || !o.normals.allFinite())) __builtin_trap();
  if (o.kind == Kind::InlineMesh &&
      (o.mesh.numTriangles() == 0 || !o.mesh.vertices.allFinite() || o.mesh.triangles.minCoeff() < 0 ||
       o.mesh.triangles.maxCoeff() >= static_cast<int>(o.mesh.numVertices())))
    __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string body(reinterpret_cast<const char*>(data) + 1, size - 1);
  fuzz::refusedOrParsed<apps::RequestError>([&] {
    switch (data[0] % 3) {
      case 0: {
        const auto r = apps::parsePlanRequest(body);
        checkObject(r.object);
        if (r.time_limit && !(*r.time_limit > 0)) __builtin_trap();
        if (r.grasps && *r.grasps < 1) __builtin_trap();
        break;
      }
      case 1: {
        const auto r = apps::parseExecuteRequest(body);
        checkObject(r.object);
        if (r.pose && !r.pose->allFinite()) __builtin_trap();
        break;
      }
      default: {
        const auto r = apps::parseRecordRequest(body);
        checkObject(r.object);
        if (!r.q.allFinite() || !std::isfinite(r.q1) || !std::isfinite(r.epsilon)) __builtin_trap();
      }
    }
  });
  return 0;
}
