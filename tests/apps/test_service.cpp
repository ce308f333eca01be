// The grasp service: its request parser (every bad field named), its answers against the CLI's functions
// run directly (the same plan for the same seed), its statuses, and the HTTP server under concurrent clients.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <future>
#include <thread>

#include "cli_runner.hpp"
#include "daemon.hpp"
#include "tipgrasp/apps/execute_commands.hpp"
#include "tipgrasp/apps/grasp_service.hpp"
#include "tipgrasp/apps/hand_commands.hpp"
#include "tipgrasp/apps/http_service.hpp"
#include "tipgrasp/apps/plan_commands.hpp"
#include "tipgrasp/apps/service_requests.hpp"
#include "tipgrasp/learning/many_grasps.hpp"
#include "tipgrasp/learning/memory.hpp"

// Last: it brings <resolv.h>, whose _res macro breaks Eigen's headers included after it.
#include <httplib.h>

namespace {

using namespace tipgrasp;
using apps::RequestError;

// The field a bad body is refused for ("?" if it is accepted).
std::string refusedField(const std::string& body) {
  try {
    apps::parsePlanRequest(body);
  } catch (const RequestError& e) {
    EXPECT_FALSE(std::string(e.what()).empty());
    return e.field();
  }
  return "?";
}

TEST(ServiceRequests, PlanRequestsTakeTheCliFieldsWithTheirDefaults) {
  const auto r = apps::parsePlanRequest(R"({"object": "box"})");
  EXPECT_EQ(r.object.kind, apps::ObjectRequest::Kind::Named);
  EXPECT_EQ(r.object.name, "box");
  EXPECT_EQ(r.heuristic, "kdtree");
  EXPECT_EQ(r.seed, 1u);
  EXPECT_FALSE(r.grasps);
  EXPECT_FALSE(r.record);
  const auto full = apps::parsePlanRequest(
      R"({"object": "glue.stl", "unit": "mm", "hand": "sdh", "heuristic": "rstar", "seed": 18446744073709551615,
          "time_limit": 0.5, "alpha": 2, "grasps": 100, "threads": 2, "budget_s": 3, "record": true})");
  EXPECT_EQ(full.object.unit, "mm");
  EXPECT_EQ(full.seed, 18446744073709551615u);
  EXPECT_EQ(full.grasps, 100u);
  EXPECT_DOUBLE_EQ(*full.time_limit, 0.5);
  EXPECT_DOUBLE_EQ(*full.budget_s, 3.0);
  EXPECT_TRUE(full.record);
  const auto mesh = apps::parsePlanRequest(
      R"({"mesh": {"vertices": [[0,0,0],[1,0,0],[0,1,0]], "triangles": [[0,1,2]]}, "name": "tri"})");
  EXPECT_EQ(mesh.object.kind, apps::ObjectRequest::Kind::InlineMesh);
  EXPECT_EQ(mesh.object.mesh.vertices.cols(), 3);
  EXPECT_EQ(mesh.object.name, "tri");
  const auto cloud =
      apps::parsePlanRequest(R"({"cloud": {"points": [[0,0,0]], "normals": [[0,0,1]]}, "unit": "cm"})");
  EXPECT_EQ(cloud.object.kind, apps::ObjectRequest::Kind::InlineCloud);
  EXPECT_EQ(apps::parsePlanRequest(R"({"cloud": "/tmp/x.pcd"})").object.kind,
            apps::ObjectRequest::Kind::CloudFile);
}

TEST(ServiceRequests, EveryBadFieldIsNamed) {
  EXPECT_EQ(refusedField("not json"), "");
  EXPECT_EQ(refusedField("[1, 2]"), "");
  EXPECT_EQ(refusedField("{}"), "object");
  EXPECT_EQ(refusedField(R"({"object": "box", "sed": 3})"), "sed");
  EXPECT_EQ(refusedField(R"({"object": 3})"), "object");
  EXPECT_EQ(refusedField(R"({"object": ""})"), "object");
  EXPECT_EQ(refusedField(R"({"object": "box", "mesh": {}})"), "mesh");
  EXPECT_EQ(refusedField(R"({"object": "box", "seed": -1})"), "seed");
  EXPECT_EQ(refusedField(R"({"object": "box", "seed": 1.5})"), "seed");
  EXPECT_EQ(refusedField(R"({"object": "box", "seed": "1"})"), "seed");
  EXPECT_EQ(refusedField(R"({"object": "box", "time_limit": 0})"), "time_limit");
  EXPECT_EQ(refusedField(R"({"object": "box", "time_limit": 1e308})"), "time_limit");
  EXPECT_EQ(refusedField(R"({"object": "box", "grasps": 0})"), "grasps");
  EXPECT_EQ(refusedField(R"({"object": "box", "heuristic": "magic"})"), "heuristic");
  EXPECT_EQ(refusedField(R"({"object": "box", "unit": "furlong"})"), "unit");
  EXPECT_EQ(refusedField(R"({"object": "box", "record": 1})"), "record");
  EXPECT_EQ(refusedField(R"({"object": "box", "name": "x"})"), "name");
  EXPECT_EQ(refusedField(R"({"mesh": {"vertices": [[0,0,0]], "triangles": [[0,1,2]]}})"), "mesh.triangles");
  EXPECT_EQ(refusedField(R"({"mesh": {"vertices": [[0,0]], "triangles": [[0,0,0]]}})"), "mesh.vertices[0]");
  EXPECT_EQ(refusedField(R"({"mesh": {"vertices": [[0,0,"a"]], "triangles": [[0,0,0]]}})"),
            "mesh.vertices[0]");
  EXPECT_EQ(refusedField(R"({"cloud": {"points": [[0,0,0]], "normals": []}})"), "cloud.normals");
  EXPECT_EQ(refusedField(R"({"cloud": {"points": [[0,0,0],[1,1,1]], "normals": [[0,0,1]]}})"),
            "cloud.normals");
  EXPECT_THROW(apps::parseExecuteRequest(R"({"object": "box", "pose": [0, 1]})"), RequestError);
  try {
    apps::parseRecordRequest(R"({"object": "box", "grasp": {"q": [0], "contacts": [], "q1": 0.1}})");
    FAIL();
  } catch (const RequestError& e) {
    EXPECT_EQ(e.field(), "grasp.contacts");
  }
}

struct TempDir {
  std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("tipgrasp_service_" + std::to_string(::getpid()));
  TempDir() { std::filesystem::create_directories(path); }
  ~TempDir() { std::filesystem::remove_all(path); }
};

const apps::GraspService& service() {
  static const TempDir cache;
  static const apps::GraspService s([] {
    apps::GraspServiceOptions o;
    o.preload = {"box"};
    o.memory = cache.path / "memory.db";
    return o;
  }());
  return s;
}

Json post(const std::string& path, const std::string& body, int expected_status = 200) {
  const auto r = service().handle("POST", path, body);
  EXPECT_EQ(r.status, expected_status) << r.body.dump();
  return r.body;
}

// A plan through the service is the plan the CLI's functions make with the same seed.
TEST(GraspService, APlanIsTheCliPlanOfTheSameSeed) {
  const auto reply = post("/plan", R"({"object": "box", "seed": 4})");
  const auto box = apps::loadObjectArgument("box", std::nullopt);
  const learning::PlanningSession session(apps::loadHand("sdh"), grasping::defaultCacheDirectory());
  grasping::PlannerOptions o;
  o.search.alpha = learning::defaultAlpha("kdtree");
  Rng rng(4);
  const auto plan = session.plan(box, session.hfts(box), o, rng);
  const auto cli = apps::planReport(session, box, plan, o, 4);
  EXPECT_EQ(reply["status"], cli["status"]);
  EXPECT_EQ(reply["q"], cli["q"]);
  EXPECT_EQ(reply["contacts"], cli["contacts"]);
  EXPECT_EQ(reply["params"]["planner"], cli["params"]["planner"]);
}

TEST(GraspService, ManyGraspsCarryTheirSeedsAndABudgetIsAnsweredWithItsStatus) {
  const auto many = post("/plan", R"({"object": "box", "seed": 2, "grasps": 6})");
  ASSERT_TRUE(many["grasps"].is_array());
  const auto seeds = learning::graspSeeds(2, 24);
  for (const auto& g : many["grasps"]) {
    EXPECT_EQ(g["status"], "found");
    EXPECT_NE(std::find(seeds.begin(), seeds.end(), g["seed"].get<std::uint64_t>()), seeds.end());
  }
  EXPECT_LE(many["grasps"].size(), 6u);
  // 1000 grasps of 0.2 s each cannot fit 0.3 s: the reply says so, within the budget and one plan.
  const auto late = post("/plan", R"({"object": "box", "grasps": 1000, "time_limit": 0.2, "budget_s": 0.3})");
  EXPECT_TRUE(late["time_limit_reached"].get<bool>());
  EXPECT_NE(late["status"], "complete");
  EXPECT_LT(late["time_s"].get<double>(), 0.3 + 0.2 + 0.5);
}

TEST(GraspService, BadRequestsAndUnknownEndpointsGetTheirStatus) {
  EXPECT_EQ(post("/plan", R"({"object": "box", "seed": "x"})", 400)["field"], "seed");
  EXPECT_EQ(post("/plan", R"({"object": "unicorn"})", 422)["error"].get<std::string>().find("unicorn") !=
                std::string::npos,
            true);
  EXPECT_EQ(service().handle("GET", "/nowhere", "").status, 404);
  EXPECT_EQ(service().handle("GET", "/plan", "").status, 405);
  const auto health = service().handle("GET", "/health", "");
  EXPECT_EQ(health.status, 200);
  EXPECT_EQ(health.body["status"], "ok");
}

// An object sent inline as a cloud with normals (the ball's surface samples) is planned as the same samples
// loaded from a file would be: found, on the request's name, with contacts on the ball's surface.
TEST(GraspService, AnInlineCloudIsPlannedOn) {
  const auto ball = apps::loadObjectArgument("ball", std::nullopt);
  Json points = Json::array(), normals = Json::array();
  for (Eigen::Index i = 0; i < ball.surfacePoints().cols(); i += 2) {
    points.push_back(toJson(Eigen::Vector3d(ball.surfacePoints().col(i))));
    normals.push_back(toJson(Eigen::Vector3d(ball.surfaceNormals().col(i))));
  }
  const Json request{
      {"cloud", {{"points", points}, {"normals", normals}}}, {"name", "sent-ball"}, {"seed", 2}};
  const auto reply = post("/plan", request.dump());
  EXPECT_EQ(reply["object"], "sent-ball");
  ASSERT_EQ(reply["status"], "found") << reply.dump();
  const double radius = ball.size().maxCoeff() / 2;
  for (const auto& c : reply["contacts"])
    EXPECT_NEAR((contactFromJson(c, "contact").p - ball.centerOfMass()).norm(), radius, 2e-3);
}

// execute through the service is the CLI's pick: the same plan, motion and outcome for the same seed and
// pose.
TEST(GraspService, AnExecutionIsTheCliPickOfTheSameSeed) {
  const auto reply = post("/execute", R"({"object": "box", "seed": 3, "pose": [0.05, -0.05, 0.4]})");
  const auto cell = std::make_shared<const kinematics::Cell>(kinematics::loadCell(apps::defaultCellFile()));
  const learning::PlanningSession session(apps::loadHand(cell->hand_urdf.string()),
                                          grasping::defaultCacheDirectory());
  const auto box = apps::loadObjectArgument("box", std::nullopt);
  apps::PickOptions pick;
  pick.planner.search.alpha = learning::defaultAlpha("kdtree");
  Rng rng(3);
  const auto [X_WO, r] = apps::pickInCell(session, cell, box, session.hfts(box),
                                          Eigen::VectorXd(Eigen::Vector3d(0.05, -0.05, 0.4)), 3, pick, rng);
  const auto cli = apps::pickReport(session, box, X_WO, r, pick, 3);
  EXPECT_EQ(reply["status"], cli["status"]);
  EXPECT_EQ(reply["q_arm"], cli["q_arm"]);
  EXPECT_EQ(reply["plan"]["q"], cli["plan"]["q"]);
  EXPECT_EQ(reply["physics"]["outcome"], cli["physics"]["outcome"]);
}

// record stores a grasp the service planned (its JSON as it came) in the memory; a plan with "record" too.
TEST(GraspService, RecordStoresAPlannedGraspInTheMemory) {
  const auto plan = post("/plan", R"({"object": "box", "seed": 5})");
  ASSERT_EQ(plan["status"], "found");
  Json request{{"object", "box"}, {"grasp", plan}, {"outcome", "succeeded"}};
  const auto first = post("/record", request.dump());
  EXPECT_EQ(first["status"], "recorded");
  const auto second = post("/plan", R"({"object": "box", "seed": 5, "record": true})");
  EXPECT_GT(second["recorded_experience"].get<std::int64_t>(),
            first["recorded_experience"].get<std::int64_t>());
  const auto memory = learning::Memory::open(service().options().memory, apps::loadHand("sdh"));
  EXPECT_EQ(memory->allExperiences().size(), 2u);
  request["grasp"]["q"] = Json::array({0.1});
  EXPECT_EQ(post("/record", request.dump(), 400)["field"], "grasp.q");
}

// Four clients at once over HTTP: every answer is the one the service gives alone.
TEST(HttpService, ConcurrentClientsGetTheAnswersTheServiceGivesAlone) {
  apps::HttpServiceOptions o;
  o.port = 0;
  apps::HttpService http(service(), o);
  std::thread server([&] { http.run(); });
  std::vector<std::future<std::pair<int, Json>>> replies;
  for (int c = 0; c < 4; ++c)
    replies.push_back(std::async(std::launch::async, [&, c] {
      httplib::Client client("127.0.0.1", http.port());
      client.set_read_timeout(60, 0);
      const auto r =
          client.Post("/plan", Json{{"object", "box"}, {"seed", 10 + c}}.dump(), "application/json");
      return r ? std::pair{r->status, Json::parse(r->body)} : std::pair{-1, Json()};
    }));
  for (int c = 0; c < 4; ++c) {
    const auto [status, body] = replies[static_cast<std::size_t>(c)].get();
    ASSERT_EQ(status, 200);
    const auto alone = post("/plan", Json{{"object", "box"}, {"seed", 10 + c}}.dump());
    EXPECT_EQ(body["q"], alone["q"]);
  }
  httplib::Client client("127.0.0.1", http.port());
  const auto bad = client.Post("/plan", "{", "application/json");
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400);
  const auto none = client.Get("/nowhere");
  ASSERT_TRUE(none);
  EXPECT_EQ(none->status, 404);
  EXPECT_TRUE(Json::parse(none->body).contains("error"));
  http.stop();
  server.join();
}

// plan --grasps on the command line: each grasp is what `plan --seed <its seed>` prints, in the objective's
// order, and --threads changes nothing but the time.
TEST(PlanGrasps, EachGraspIsThePlanOfItsSeedWhateverTheThreads) {
  const auto one = test::cli("plan --object ball --grasps 5 --threads 1 --seed 7", 300);
  const auto two = test::cli("plan --object ball --grasps 5 --threads 2 --seed 7", 300);
  ASSERT_EQ(one.code, 0) << one.err;
  ASSERT_EQ(two.code, 0) << two.err;
  const auto a = Json::parse(one.out), b = Json::parse(two.out);
  EXPECT_EQ(a["status"], "complete");
  EXPECT_EQ(a["threads"], 1);
  EXPECT_EQ(b["threads"], 2);
  ASSERT_EQ(a["grasps"].size(), 5u);
  ASSERT_EQ(b["grasps"].size(), 5u);
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(a["grasps"][k]["q"], b["grasps"][k]["q"]);
    if (k > 0) {
      EXPECT_GE(a["grasps"][k - 1]["objective"].get<double>(), a["grasps"][k]["objective"].get<double>());
    }
  }
  const auto seed = a["grasps"][2]["seed"].get<std::uint64_t>();
  const auto single = test::cli("plan --object ball --seed " + std::to_string(seed), 300);
  ASSERT_EQ(single.code, 0) << single.err;
  EXPECT_EQ(Json::parse(single.out)["q"], a["grasps"][2]["q"]);
  const auto bad = test::cli("plan --object ball --grasps 0", 60);
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("grasps"), std::string::npos) << bad.err;
}

// `tipgrasp serve` end to end: it prints where it listens, answers the example client and curl-like requests,
// and exits 0 on SIGTERM.
TEST(Serve, AnswersOverHttpAndStopsOnSigterm) {
  test::Daemon serve({TIPGRASP_CLI, "serve", "--listen", "127.0.0.1:0", "--preload", "ball"}, true);
  std::string line;
  for (int i = 0; i < 20 && line.find("listening on http://") == std::string::npos; ++i)
    line = serve.line(60);
  ASSERT_NE(line.find("listening on http://127.0.0.1:"), std::string::npos) << line;
  const auto at = line.find("127.0.0.1:") + 10;
  const int port = std::stoi(line.substr(at));
  httplib::Client client("127.0.0.1", port);
  client.set_read_timeout(60, 0);
  const auto health = client.Get("/health");
  ASSERT_TRUE(health);
  EXPECT_EQ(Json::parse(health->body)["status"], "ok");
  const auto plan = client.Post("/plan", R"({"object": "ball", "grasps": 3, "seed": 7})", "application/json");
  ASSERT_TRUE(plan);
  ASSERT_EQ(plan->status, 200) << plan->body;
  const auto cli = test::cli("plan --object ball --grasps 3 --seed 7", 300);
  ASSERT_EQ(cli.code, 0);
  EXPECT_EQ(Json::parse(plan->body)["grasps"][0]["q"], Json::parse(cli.out)["grasps"][0]["q"]);
  const std::string example =
      std::string(TIPGRASP_SERVICE_CLIENT) + " 127.0.0.1 " + std::to_string(port) + " ball 4 > /dev/null";
  EXPECT_EQ(std::system(example.c_str()), 0);
  const auto [code, rest] = serve.signal(SIGTERM);
  EXPECT_EQ(code, 0) << rest;
  EXPECT_NE(rest.find("stopped"), std::string::npos) << rest;
}

}  // namespace
