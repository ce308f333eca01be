// The memory database: round trips, M_E consumption, refusal of other hands / corrupt / foreign files, bad
// experiences, and durability under SIGKILL at random moments.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <thread>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/random_geometry.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/learning/memory.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::learning;
namespace fs = std::filesystem;

const std::string kSdh = std::string(TIPGRASP_DATA_DIR) + "/hands/sdh/sdh.urdf";
const kinematics::HandModel& sdh() {
  static const auto h = kinematics::HandModel::fromUrdfFile(kSdh);
  return h;
}

void removeDatabase(const fs::path& p) {
  for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(p.string() + suffix);
}

// A database path under the temp dir, free at construction and removed with SQLite's -wal and -shm files at
// scope exit. Declared before the Memory that opens it, so the database is closed first.
class FreshFile {
 public:
  explicit FreshFile(const std::string& name)
      : path_(fs::temp_directory_path() /
              ("tipgrasp_test_" + name + "_" + std::to_string(::getpid()) + ".db")) {
    removeDatabase(path_);
  }
  ~FreshFile() { removeDatabase(path_); }
  FreshFile(const FreshFile&) = delete;
  FreshFile& operator=(const FreshFile&) = delete;
  const fs::path& path() const { return path_; }
  operator const fs::path&() const { return path_; }

 private:
  fs::path path_;
};

Experience experience(double v, const std::string& object = "box") {
  Experience e;
  e.object = object;
  e.q = Eigen::VectorXd::Constant(7, v);
  e.centroid_distance = 0.01 * v;
  e.q1 = 0.2;
  e.epsilon = 0.001;
  return e;
}

// Runs SQL on the memory's file directly (to damage or age it as another program would).
void execSql(const fs::path& file, const char* statement) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
  char* err = nullptr;
  EXPECT_EQ(sqlite3_exec(db, statement, nullptr, nullptr, &err), SQLITE_OK) << (err ? err : "");
  sqlite3_free(err);
  sqlite3_close(db);
}

}  // namespace

TEST(Memory, ExperiencesGenerationsAndModelsRoundTrip) {
  const FreshFile file("roundtrip");
  Eigen::MatrixXd M = Eigen::MatrixXd::Random(7, 3000);
  {
    auto m = Memory::open(file, sdh());
    EXPECT_FALSE(m->latestGeneration().has_value());
    EXPECT_THROW(m->manifold(), FileError);
    const auto a = m->addExperience(experience(0.1));
    const auto b = m->addExperience(experience(0.2, "rivella"));
    ASSERT_EQ(m->pendingExperiences().size(), 2u);
    GenerationRecord r;
    r.generation = 0;
    r.new_samples = 17;
    r.components = 3;
    r.bic = -123.5;
    r.experiences = 1;
    r.durations = Json{{"gmm", 1.5}};
    m->commitGeneration(r, M, {{"forest", std::vector<char>{'x', 'y'}}}, {a}, 500);
    const auto pending = m->pendingExperiences();
    ASSERT_EQ(pending.size(), 1u);
    EXPECT_EQ(pending[0].id, b);
    EXPECT_EQ(pending[0].object, "rivella");
    EXPECT_EQ(m->allExperiences().size(), 2u);
  }
  auto m = Memory::open(file, sdh());  // reopened: everything is still there
  EXPECT_EQ(m->latestGeneration(), 0);
  EXPECT_EQ(m->manifold(), M);
  EXPECT_EQ(m->manifoldHistory(0).cols(), 500);
  const auto gens = m->generations();
  ASSERT_EQ(gens.size(), 1u);
  EXPECT_EQ(gens[0].new_samples, 17u);
  EXPECT_EQ(gens[0].components, 3);
  EXPECT_EQ(gens[0].bic, -123.5);
  EXPECT_EQ(gens[0].durations["gmm"], 1.5);
  const auto model = m->model("forest");
  ASSERT_TRUE(model.has_value());
  EXPECT_EQ(model->second, (std::vector<char>{'x', 'y'}));
  EXPECT_FALSE(m->model("rstar").has_value());
  const auto all = m->allExperiences();
  EXPECT_EQ(all[1].q, Eigen::VectorXd::Constant(7, 0.2));
  EXPECT_DOUBLE_EQ(all[1].centroid_distance, 0.002);
  EvaluationRecord ev;
  ev.generation = 0;
  ev.object = "box";
  ev.heuristic = "forest";
  ev.grasps = 10;
  ev.success_rate = 1.0;
  ev.mean_epsilon_cm = 0.4;
  m->addEvaluation(ev);
  ASSERT_EQ(m->evaluations().size(), 1u);
  EXPECT_EQ(m->evaluations()[0].mean_epsilon_cm, 0.4);
  // An evaluation that found no grasp: its ε and Q1 figures are NaN (SQLite would store NULL and refuse the
  // row) and read back as NaN; its time figures stay. A NaN anywhere else is refused, and stores nothing.
  EvaluationRecord none = ev;
  none.object = "rivellabig";
  none.success_rate = 0;
  none.mean_epsilon_cm = none.std_epsilon_cm = none.mean_q1 = none.std_q1 = std::nan("");
  none.mean_time_s = 1.02;
  none.extra = Json{{"epsilon_fit_cm", {{"mean", std::nan("")}}}};
  m->addEvaluation(none);
  ASSERT_EQ(m->evaluations().size(), 2u);
  const auto back = m->evaluations()[1];
  EXPECT_EQ(back.object, "rivellabig");
  EXPECT_TRUE(std::isnan(back.mean_epsilon_cm) && std::isnan(back.std_epsilon_cm));
  EXPECT_TRUE(std::isnan(back.mean_q1) && std::isnan(back.std_q1));
  EXPECT_EQ(back.mean_time_s, 1.02);
  EXPECT_EQ(m->evaluations()[0].mean_epsilon_cm, 0.4);  // found grasps: unchanged
  EvaluationRecord bad = ev;
  bad.object = "pen";
  bad.success_rate = 0.5;  // some grasps were found, so their mean ε cannot be NaN
  bad.mean_epsilon_cm = std::nan("");
  EXPECT_THROW(m->addEvaluation(bad), InvalidArgument);
  bad = ev;
  bad.object = "pen";
  bad.mean_time_s = std::numeric_limits<double>::infinity();
  EXPECT_THROW(m->addEvaluation(bad), InvalidArgument);
  bad = ev;
  bad.success_rate = 1.5;
  EXPECT_THROW(m->addEvaluation(bad), InvalidArgument);
  EXPECT_EQ(m->evaluations().size(), 2u);
  // A second generation with the same number is refused and changes nothing.
  GenerationRecord dup;
  EXPECT_THROW(m->commitGeneration(dup, M * 2, {}, {}), FileError);
  EXPECT_EQ(m->manifold(), M);
}

TEST(Memory, RefusesAnotherHandCorruptAndForeignFiles) {
  const FreshFile file("refuse");
  Memory::open(file, sdh())->addExperience(experience(0.3));
  const auto other = kinematics::HandModel::fromUrdfFile(std::string(TIPGRASP_TEST_DATA_DIR) +
                                                         "/hands/four_finger/four_finger.urdf");
  try {
    Memory::open(file, other);
    FAIL();
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("memory of hand"), std::string::npos) << e.what();
  }
  // Random bytes.
  const FreshFile junk("junk");
  {
    std::ofstream out(junk.path(), std::ios::binary);
    Rng rng(1);
    for (int i = 0; i < 8192; ++i) out.put(static_cast<char>(rng.uniformIndex(256)));
  }
  EXPECT_THROW(Memory::open(junk, sdh()), FileError);
  // A real SQLite database made by something else.
  const FreshFile foreign("foreign");
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(foreign.path().c_str(), &db), SQLITE_OK);
    sqlite3_exec(db, "CREATE TABLE t(x); INSERT INTO t VALUES (1);", nullptr, nullptr, nullptr);
    sqlite3_close(db);
  }
  try {
    Memory::open(foreign, sdh());
    FAIL();
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("other tables"), std::string::npos) << e.what();
  }
  // A page of the tipgrasp memory overwritten (after closing, so no WAL is left): refused, not misread.
  {
    auto m = Memory::open(file, sdh());
    GenerationRecord r;
    m->commitGeneration(r, Eigen::MatrixXd::Random(7, 20000), {}, {});
  }
  {
    sqlite3* db = nullptr;
    sqlite3_open(file.path().c_str(), &db);
    sqlite3_exec(db, "PRAGMA wal_checkpoint(TRUNCATE); PRAGMA journal_mode=DELETE;", nullptr, nullptr,
                 nullptr);
    sqlite3_close(db);
    std::fstream f(file.path(), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(4096 * 3);
    for (int i = 0; i < 4096; ++i) f.put(static_cast<char>(0xA5));
  }
  EXPECT_THROW(Memory::open(file, sdh()), FileError);
}

TEST(Memory, BadExperiencesAreRefused) {
  const FreshFile file("bad");
  auto m = Memory::open(file, sdh());
  auto e = experience(0.1);
  e.q[3] = std::nan("");
  EXPECT_THROW(m->addExperience(e), InvalidArgument);
  e.q = Eigen::VectorXd::Zero(6);
  EXPECT_THROW(m->addExperience(e), InvalidArgument);
  EXPECT_TRUE(m->pendingExperiences().empty());
  EXPECT_THROW(m->commitGeneration({}, Eigen::MatrixXd::Zero(6, 10), {}, {}), InvalidArgument);
}

// Experiences keep their grasp γ (R*'s input, Eq. 12) bit for bit; bad contacts are refused and store
// nothing.
TEST(Memory, ExperienceContactsRoundTripAndBadOnesAreRefused) {
  const FreshFile file("contacts");
  Rng rng(9);
  auto e = experience(0.4);
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d n = tipgrasp::normalVector3(rng);
    e.contacts.push_back(Contact{tipgrasp::normalVector3(rng) * 0.03, n.normalized()});
  }
  {
    auto m = Memory::open(file, sdh());
    m->addExperience(e);
    m->addExperience(experience(0.5));  // none (as before schema 2)
    auto bad = e;
    bad.contacts.pop_back();  // not one per fingertip
    EXPECT_THROW(m->addExperience(bad), InvalidArgument);
    bad = e;
    bad.contacts[1].p.x() = std::nan("");
    EXPECT_THROW(m->addExperience(bad), InvalidArgument);
    bad = e;
    bad.contacts[2].n *= 2.0;  // not a unit normal
    EXPECT_THROW(m->addExperience(bad), InvalidArgument);
  }
  const auto all = Memory::open(file, sdh())->allExperiences();
  ASSERT_EQ(all.size(), 2u);
  ASSERT_EQ(all[0].contacts.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(all[0].contacts[i].p, e.contacts[i].p);
    EXPECT_EQ(all[0].contacts[i].n, e.contacts[i].n);
  }
  EXPECT_TRUE(all[1].contacts.empty());
}

// A memory of schema 1 (experiences without contacts, as sessions before this one wrote them) is upgraded in
// place when opened for its hand and keeps everything; for another hand, or with a schema this build does not
// know, it is refused and left alone.
TEST(Memory, OlderSchemasAreUpgradedAndUnknownSchemasRefused) {
  const FreshFile file("schema");
  {
    auto m = Memory::open(file, sdh());
    m->addExperience(experience(0.1));
    GenerationRecord r;
    m->commitGeneration(r, Eigen::MatrixXd::Constant(7, 50, 0.3), {}, {});
  }
  auto sql = [&](const char* statement) { execSql(file.path(), statement); };
  auto schema = [&] {
    sqlite3* db = nullptr;
    sqlite3_open(file.path().c_str(), &db);
    sqlite3_stmt* s = nullptr;
    sqlite3_prepare_v2(db, "SELECT value FROM meta WHERE key = 'schema_version'", -1, &s, nullptr);
    std::string v =
        sqlite3_step(s) == SQLITE_ROW ? reinterpret_cast<const char*>(sqlite3_column_text(s, 0)) : "";
    sqlite3_finalize(s);
    sqlite3_close(db);
    return v;
  };
  // Back to schema 1 as it was written: no contacts column, no outcome column.
  sql("ALTER TABLE experiences DROP COLUMN contacts; ALTER TABLE experiences DROP COLUMN outcome; UPDATE "
      "meta "
      "SET value = '1' WHERE key = 'schema_version';");
  ASSERT_EQ(schema(), "1");
  const auto other = kinematics::HandModel::fromUrdfFile(std::string(TIPGRASP_TEST_DATA_DIR) +
                                                         "/hands/four_finger/four_finger.urdf");
  EXPECT_THROW(Memory::open(file, other), FileError);
  EXPECT_EQ(schema(), "1");  // another hand's memory is refused before anything is changed
  {
    auto m = Memory::open(file, sdh());
    EXPECT_EQ(schema(), "3");
    const auto old = m->allExperiences();
    ASSERT_EQ(old.size(), 1u);
    EXPECT_EQ(old[0].q, experience(0.1).q);
    EXPECT_TRUE(old[0].contacts.empty());
    EXPECT_TRUE(old[0].outcome.empty());
    EXPECT_EQ(m->manifold(), Eigen::MatrixXd::Constant(7, 50, 0.3));
    auto e = experience(0.2);
    e.contacts.assign(3, Contact{Eigen::Vector3d(0.01, 0.02, 0.03), Eigen::Vector3d::UnitX()});
    e.outcome = "succeeded";
    m->addExperience(e);
    EXPECT_EQ(m->allExperiences().at(1).contacts.size(), 3u);
    EXPECT_EQ(m->allExperiences().at(1).outcome, "succeeded");
  }
  // Schema 2 (contacts, no outcome) gains the outcome column and keeps what it had.
  sql("ALTER TABLE experiences DROP COLUMN outcome; UPDATE meta SET value = '2' WHERE key = "
      "'schema_version';");
  {
    auto m = Memory::open(file, sdh());
    EXPECT_EQ(schema(), "3");
    const auto kept = m->allExperiences();
    ASSERT_EQ(kept.size(), 2u);
    EXPECT_EQ(kept[1].contacts.size(), 3u);
    EXPECT_TRUE(kept[1].outcome.empty());  // the column was dropped with its value
  }
  sql("UPDATE meta SET value = '4' WHERE key = 'schema_version';");
  try {
    Memory::open(file, sdh());
    FAIL();
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("schema '4'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(schema(), "4");
}

// Kill a writer with SIGKILL at seeded random moments; every time the memory must open, pass the integrity
// check, hold the last generation the writer reported whole, and hold every experience it reported.
TEST(Memory, SurvivesSigkillAtAnyMoment) {
  const FreshFile file("sigkill");
  Rng rng(42);
  long last_generation_seen = -1;
  for (int round = 0; round < 6; ++round) {
    int out[2];
    ASSERT_EQ(pipe(out), 0);
    const pid_t pid = fork();
    if (pid == 0) {
      dup2(out[1], 1);
      close(out[0]);
      execl(TIPGRASP_MEMORY_CHILD, TIPGRASP_MEMORY_CHILD, file.path().c_str(), kSdh.c_str(),
            static_cast<char*>(nullptr));
      _exit(127);
    }
    close(out[1]);
    std::this_thread::sleep_for(std::chrono::milliseconds(150 + rng.uniformIndex(600)));
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the writer ended by itself";
    std::vector<long> experiences;
    long generation = -1;
    {
      FILE* in = fdopen(out[0], "r");
      char kind;
      long v;
      while (std::fscanf(in, " %c %ld", &kind, &v) == 2)
        (kind == 'E' ? experiences.push_back(v) : void(generation = v));
      std::fclose(in);
    }
    auto m = Memory::open(file, sdh());
    const auto latest = m->latestGeneration();
    // The reported generation is committed; at most one more may have committed before its line was printed.
    if (generation >= 0) {
      ASSERT_TRUE(latest.has_value());
      EXPECT_GE(*latest, generation);
      EXPECT_LE(*latest, generation + 1);
    }
    if (latest) {
      last_generation_seen = *latest;
      const Eigen::MatrixXd M = m->manifold();
      EXPECT_EQ(M.cols(), 20000);
      EXPECT_TRUE((M.array() == static_cast<double>(*latest)).all())
          << "manifold of a half-written generation";
      const auto model = m->model("forest");
      ASSERT_TRUE(model.has_value());
      EXPECT_EQ(model->first, *latest);
      EXPECT_EQ(model->second, std::vector<char>(100000, static_cast<char>(*latest % 251)));
      EXPECT_EQ(m->generations().back().generation, *latest);
    }
    std::set<long> stored;
    for (const auto& e : m->allExperiences()) stored.insert(e.id);
    for (long id : experiences) EXPECT_TRUE(stored.count(id)) << "experience " << id << " lost";
  }
  EXPECT_GE(last_generation_seen, 1) << "the writer never committed: the test did not exercise anything";
}

// Rows damaged in place (what fuzz/targets/memory_database.cpp found): a generation's JSON text that is not
// JSON, and a manifold whose rows × cols overflows 64 bits, are refused with a FileError naming the memory
// and the field; the readers of the other rows still answer.
TEST(Memory, DamagedRowsAreRefusedWithTheirField) {
  const FreshFile file("damaged");
  {
    auto m = Memory::open(file, sdh());
    m->addExperience(experience(0.1));
    m->commitGeneration(GenerationRecord{}, Eigen::MatrixXd::Constant(7, 50, 0.3), {}, {});
  }
  auto sql = [&](const char* statement) { execSql(file.path(), statement); };
  sql("UPDATE generations SET durations = '{\"dreaming_s\": 1.' ; "
      "UPDATE manifold SET rows = 4294967296, cols = 4294967296;");
  const auto m = Memory::open(file, sdh());
  auto refusal = [](auto read) -> std::string {
    try {
      read();
    } catch (const FileError& e) {
      return e.what();
    }
    return "";
  };
  const std::string json = refusal([&] { m->generations(); });
  EXPECT_NE(json.find(file.path().string()), std::string::npos) << json;
  EXPECT_NE(json.find("a generation's durations as JSON text"), std::string::npos) << json;
  const std::string matrix = refusal([&] { m->manifold(); });
  EXPECT_NE(matrix.find("a manifold of 4294967296 x 4294967296 doubles"), std::string::npos) << matrix;
  EXPECT_NE(matrix.find("2800 bytes"), std::string::npos) << matrix;
  EXPECT_EQ(m->allExperiences().size(), 1u);
  EXPECT_EQ(m->manifoldHistory(0).cols(), 50);
}
