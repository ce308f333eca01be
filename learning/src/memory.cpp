#include "tipgrasp/learning/memory.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <limits>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp::learning {
namespace {

constexpr const char* kFormat = "tipgrasp-memory";
// 2: experiences keep their contacts (a nullable BLOB of f × 6 doubles: p then n of each, object frame).
// 3: experiences keep the outcome of their execution (nullable TEXT: NULL when planned only).
constexpr int kSchemaVersion = 3;

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS generations(
  generation INTEGER PRIMARY KEY, created TEXT NOT NULL, new_samples INTEGER NOT NULL, components INTEGER NOT NULL,
  bic REAL NOT NULL, experiences INTEGER NOT NULL, durations TEXT NOT NULL, parameters TEXT NOT NULL,
  figures TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS manifold(id INTEGER PRIMARY KEY CHECK (id = 0), generation INTEGER NOT NULL,
  rows INTEGER NOT NULL, cols INTEGER NOT NULL, data BLOB NOT NULL);
CREATE TABLE IF NOT EXISTS manifold_history(generation INTEGER PRIMARY KEY, rows INTEGER NOT NULL,
  cols INTEGER NOT NULL, data BLOB NOT NULL);
CREATE TABLE IF NOT EXISTS experiences(id INTEGER PRIMARY KEY AUTOINCREMENT, object TEXT NOT NULL, q BLOB NOT NULL,
  centroid_distance REAL NOT NULL, q1 REAL NOT NULL, epsilon REAL NOT NULL, generation INTEGER NOT NULL,
  consumed_by INTEGER, created TEXT NOT NULL, contacts BLOB, outcome TEXT);
CREATE INDEX IF NOT EXISTS experiences_pending ON experiences(consumed_by);
CREATE TABLE IF NOT EXISTS models(kind TEXT PRIMARY KEY, generation INTEGER NOT NULL, data BLOB NOT NULL);
CREATE TABLE IF NOT EXISTS evaluations(generation INTEGER NOT NULL, object TEXT NOT NULL, heuristic TEXT NOT NULL,
  grasps INTEGER NOT NULL, success_rate REAL NOT NULL, mean_epsilon_cm REAL NOT NULL, std_epsilon_cm REAL NOT NULL,
  mean_q1 REAL NOT NULL, std_q1 REAL NOT NULL, mean_time_s REAL NOT NULL, std_time_s REAL NOT NULL,
  extra TEXT NOT NULL, PRIMARY KEY (generation, object, heuristic));
)sql";

std::string now() {
  const auto t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace

struct Memory::Db {
  sqlite3* db = nullptr;
  std::string file;
  ~Db() {
    if (db) sqlite3_close(db);
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw FileError(describeMismatch("memory database " + file, what,
                                     std::string("SQLite: ") + (db ? sqlite3_errmsg(db) : "cannot open")));
  }
  void exec(const char* sql) {
    char* err = nullptr;
    if (sqlite3_exec(db, sql, nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string msg = err ? err : "?";
      sqlite3_free(err);
      throw FileError(
          describeMismatch("memory database " + file, std::string("to run: ") + sql, "SQLite: " + msg));
    }
  }
};

namespace {

class Stmt {
 public:
  Stmt(Memory::Db& db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db.db, sql, -1, &s_, nullptr) != SQLITE_OK)
      db.fail(std::string("a statement: ") + sql);
  }
  ~Stmt() { sqlite3_finalize(s_); }
  Stmt& bind(int i, std::int64_t v) {
    sqlite3_bind_int64(s_, i, v);
    return *this;
  }
  Stmt& bind(int i, double v) {
    sqlite3_bind_double(s_, i, v);
    return *this;
  }
  Stmt& bind(int i, const std::string& v) {
    sqlite3_bind_text(s_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Stmt& bindBlob(int i, const void* p, std::size_t n) {
    sqlite3_bind_blob64(s_, i, n ? p : "", n, SQLITE_TRANSIENT);
    return *this;
  }
  Stmt& bindNull(int i) {
    sqlite3_bind_null(s_, i);
    return *this;
  }
  /// true while there is a row.
  bool step() {
    const int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    db_.fail("a successful step");
  }
  void run() {
    step();
    sqlite3_reset(s_);
  }
  std::int64_t i64(int c) const { return sqlite3_column_int64(s_, c); }
  double f64(int c) const { return sqlite3_column_double(s_, c); }
  std::string text(int c) const {
    const auto* p = sqlite3_column_text(s_, c);
    return p ? reinterpret_cast<const char*>(p) : "";
  }
  std::vector<char> blob(int c) const {
    const auto* p = static_cast<const char*>(sqlite3_column_blob(s_, c));
    const int n = sqlite3_column_bytes(s_, c);
    return p ? std::vector<char>(p, p + n) : std::vector<char>{};
  }
  bool isNull(int c) const { return sqlite3_column_type(s_, c) == SQLITE_NULL; }

 private:
  Memory::Db& db_;
  sqlite3_stmt* s_ = nullptr;
};

class Transaction {
 public:
  explicit Transaction(Memory::Db& db) : db_(db) { db_.exec("BEGIN IMMEDIATE"); }
  void commit() {
    db_.exec("COMMIT");
    done_ = true;
  }
  ~Transaction() {
    if (!done_) sqlite3_exec(db_.db, "ROLLBACK", nullptr, nullptr, nullptr);
  }

 private:
  Memory::Db& db_;
  bool done_ = false;
};

Eigen::MatrixXd matrixFromBlob(const std::vector<char>& b, std::int64_t rows, std::int64_t cols,
                               Memory::Db& db, const char* what) {
  // rows × cols compared without overflow: a corrupt row may hold any two integers.
  const auto n = static_cast<std::size_t>(std::max<std::int64_t>(rows, 0));
  if (rows < 0 || cols < 0 || (n > 0 && static_cast<std::size_t>(cols) > b.size() / sizeof(double) / n) ||
      b.size() != sizeof(double) * n * static_cast<std::size_t>(cols))
    throw FileError(describeMismatch(
        "memory database " + db.file,
        std::string(what) + " of " + std::to_string(rows) + " x " + std::to_string(cols) + " doubles",
        std::to_string(b.size()) + " bytes"));
  Eigen::MatrixXd m(rows, cols);
  if (!b.empty()) std::memcpy(m.data(), b.data(), b.size());
  return m;
}

// A JSON text column (a generation's durations, parameters, figures; an evaluation's extra). Throws
// FileError naming the column for text that is not JSON.
Json jsonColumn(const std::string& text, Memory::Db& db, const char* what) {
  try {
    return Json::parse(text);
  } catch (const Json::exception& e) {
    throw FileError(describeMismatch("memory database " + db.file, std::string(what) + " as JSON text",
                                     "'" + text.substr(0, 40) + "' (" + e.what() + ")"));
  }
}

}  // namespace

Memory::~Memory() = default;

std::unique_ptr<Memory> Memory::open(const std::filesystem::path& file, const kinematics::HandModel& hand) {
  std::unique_ptr<Memory> m(new Memory());
  m->path_ = file;
  m->dof_ = hand.numActuated();
  m->fingertips_ = hand.numFingertips();
  m->db_ = std::make_unique<Db>();
  auto& db = *m->db_;
  db.file = file.string();
  const bool existed = std::filesystem::exists(file);
  if (existed && std::filesystem::is_directory(file))
    throw FileError(describeMismatch("memory database", "a file", file.string() + " is a directory"));
  if (sqlite3_open_v2(db.file.c_str(), &db.db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
      SQLITE_OK)
    db.fail("a database that can be opened for writing");
  sqlite3_busy_timeout(db.db, 10000);
  // A file that is not SQLite fails here (SQLITE_NOTADB), a damaged one in the quick check.
  {
    char* err = nullptr;
    if (sqlite3_exec(db.db, "PRAGMA journal_mode=WAL", nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string msg = err ? err : "?";
      sqlite3_free(err);
      throw FileError(describeMismatch("memory database " + db.file, "an SQLite database (a tipgrasp memory)",
                                       "SQLite: " + msg));
    }
  }
  db.exec("PRAGMA synchronous=FULL");
  {
    Stmt s(db, "PRAGMA quick_check");
    const std::string r = s.step() ? s.text(0) : "";
    if (r != "ok")
      throw FileError(describeMismatch("memory database " + db.file,
                                       "an intact database (PRAGMA quick_check ok)",
                                       r.empty() ? "no answer" : r));
  }
  // An existing database must already be a tipgrasp memory: never add our tables to someone else's file.
  bool has_meta = false;
  {
    Stmt s(db, "SELECT count(*) FROM sqlite_master WHERE type='table' AND name='meta'");
    has_meta = s.step() && s.i64(0) > 0;
    Stmt any(db, "SELECT count(*) FROM sqlite_master");
    if (!has_meta && any.step() && any.i64(0) > 0)
      throw FileError(describeMismatch("memory database " + db.file, "a tipgrasp memory (or a new file)",
                                       "an SQLite database with other tables"));
  }
  const std::string hash = std::to_string(hand.contentHash());
  if (!has_meta) {
    Transaction t(db);
    db.exec(kSchema);
    Stmt ins(db, "INSERT INTO meta(key, value) VALUES (?, ?)");
    for (const auto& [k, v] :
         std::vector<std::pair<std::string, std::string>>{{"format", kFormat},
                                                          {"schema_version", std::to_string(kSchemaVersion)},
                                                          {"hand_name", hand.name()},
                                                          {"hand_hash", hash},
                                                          {"dof", std::to_string(hand.numActuated())},
                                                          {"created", now()}})
      ins.bind(1, k).bind(2, v).run();
    t.commit();
    return m;
  }
  std::map<std::string, std::string> meta;
  {
    Stmt s(db, "SELECT key, value FROM meta");
    while (s.step()) meta[s.text(0)] = s.text(1);
  }
  const std::string version = meta["schema_version"];
  const bool older = version == "1" || version == "2";
  if (meta["format"] != kFormat || (version != std::to_string(kSchemaVersion) && !older))
    throw FileError(describeMismatch(
        "memory database " + db.file, std::string(kFormat) + " schema " + std::to_string(kSchemaVersion),
        "format '" + meta["format"] + "' schema '" + meta["schema_version"] + "'"));
  if (meta["hand_hash"] != hash)
    throw FileError(describeMismatch("memory database " + db.file,
                                     "a memory of hand '" + hand.name() + "' (content hash " + hash + ")",
                                     "a memory of hand '" + meta["hand_name"] + "' (content hash " +
                                         meta["hand_hash"] + "); use another --memory file for this hand"));
  if (older) {  // upgrade (only a memory of this hand): experiences gain their contacts (1) and outcome (2)
    Transaction t(db);
    if (version == "1") db.exec("ALTER TABLE experiences ADD COLUMN contacts BLOB");
    db.exec("ALTER TABLE experiences ADD COLUMN outcome TEXT");
    Stmt up(db, "UPDATE meta SET value = ? WHERE key = 'schema_version'");
    up.bind(1, std::to_string(kSchemaVersion)).run();
    t.commit();
  }
  db.exec(kSchema);  // no-op for a complete schema; restores an index dropped by hand
  return m;
}

std::optional<int> Memory::latestGeneration() const {
  Stmt s(*db_, "SELECT max(generation) FROM generations");
  if (s.step() && !s.isNull(0)) return static_cast<int>(s.i64(0));
  return std::nullopt;
}

Eigen::MatrixXd Memory::manifold() const {
  Stmt s(*db_, "SELECT rows, cols, data FROM manifold WHERE id = 0");
  if (!s.step())
    throw FileError(
        describeMismatch("memory database " + db_->file, "a grasping manifold", "none yet (no generation)"));
  auto M = matrixFromBlob(s.blob(2), s.i64(0), s.i64(1), *db_, "a manifold");
  if (M.rows() != dof_) db_->fail("a manifold of the hand's dimension");
  return M;
}

Eigen::MatrixXd Memory::manifoldHistory(int generation) const {
  Stmt s(*db_, "SELECT rows, cols, data FROM manifold_history WHERE generation = ?");
  s.bind(1, static_cast<std::int64_t>(generation));
  if (!s.step())
    throw FileError(describeMismatch("memory database " + db_->file,
                                     "a manifold sample of generation " + std::to_string(generation),
                                     "none"));
  return matrixFromBlob(s.blob(2), s.i64(0), s.i64(1), *db_, "a manifold sample");
}

std::vector<GenerationRecord> Memory::generations() const {
  Stmt s(*db_,
         "SELECT generation, new_samples, components, bic, experiences, durations, parameters, figures FROM "
         "generations "
         "ORDER BY generation");
  std::vector<GenerationRecord> out;
  while (s.step()) {
    GenerationRecord g;
    g.generation = static_cast<int>(s.i64(0));
    g.new_samples = static_cast<std::size_t>(s.i64(1));
    g.components = static_cast<int>(s.i64(2));
    g.bic = s.f64(3);
    g.experiences = static_cast<std::size_t>(s.i64(4));
    g.durations = jsonColumn(s.text(5), *db_, "a generation's durations");
    g.parameters = jsonColumn(s.text(6), *db_, "a generation's parameters");
    g.figures = jsonColumn(s.text(7), *db_, "a generation's figures");
    out.push_back(std::move(g));
  }
  return out;
}

std::int64_t Memory::addExperience(const Experience& e) {
  if (e.q.size() != dof_ || !e.q.allFinite() || !std::isfinite(e.centroid_distance) || !std::isfinite(e.q1) ||
      !std::isfinite(e.epsilon))
    throw InvalidArgument(
        describeMismatch("Memory::addExperience",
                         "a finite configuration of " + std::to_string(dof_) + " joints and finite r, Q1, ε",
                         std::to_string(e.q.size()) + " joints" +
                             (e.q.allFinite() && std::isfinite(e.centroid_distance) ? "" : ", NaN")));
  const bool contacts_ok =
      e.contacts.empty() || (static_cast<int>(e.contacts.size()) == fingertips_ &&
                             std::all_of(e.contacts.begin(), e.contacts.end(), [](const Contact& c) {
                               return c.p.allFinite() && c.n.allFinite() && std::abs(c.n.norm() - 1.0) < 1e-4;
                             }));
  if (!contacts_ok)
    throw InvalidArgument(describeMismatch(
        "Memory::addExperience contacts",
        "none or " + std::to_string(fingertips_) + " (one per fingertip) with finite points and unit normals",
        std::to_string(e.contacts.size()) + " contacts, not all finite with unit normals"));
  std::vector<double> contacts;
  for (const auto& c : e.contacts)
    contacts.insert(contacts.end(), {c.p.x(), c.p.y(), c.p.z(), c.n.x(), c.n.y(), c.n.z()});
  Stmt s(
      *db_,
      "INSERT INTO experiences(object, q, centroid_distance, q1, epsilon, generation, consumed_by, created, "
      "contacts, outcome) VALUES (?, ?, ?, ?, ?, ?, NULL, ?, ?, ?)");
  s.bind(1, e.object)
      .bindBlob(2, e.q.data(), sizeof(double) * static_cast<std::size_t>(e.q.size()))
      .bind(3, e.centroid_distance)
      .bind(4, e.q1)
      .bind(5, e.epsilon)
      .bind(6, static_cast<std::int64_t>(e.generation))
      .bind(7, now());
  if (contacts.empty())
    s.bindNull(8);
  else
    s.bindBlob(8, contacts.data(), sizeof(double) * contacts.size());
  if (e.outcome.empty())
    s.bindNull(9);
  else
    s.bind(9, e.outcome);
  s.run();
  return sqlite3_last_insert_rowid(db_->db);
}

namespace {
std::vector<Experience> readExperiences(Memory::Db& db, const char* sql, int dof, int fingertips) {
  Stmt s(db, sql);
  std::vector<Experience> out;
  while (s.step()) {
    Experience e;
    e.id = s.i64(0);
    e.object = s.text(1);
    e.q = matrixFromBlob(s.blob(2), dof, 1, db, "an experience");
    e.centroid_distance = s.f64(3);
    e.q1 = s.f64(4);
    e.epsilon = s.f64(5);
    e.generation = static_cast<int>(s.i64(6));
    if (!s.isNull(7)) {
      const auto c = matrixFromBlob(s.blob(7), 6, fingertips, db, "an experience's contacts");
      for (int i = 0; i < fingertips; ++i)
        e.contacts.push_back(Contact{c.col(i).head<3>(), c.col(i).tail<3>()});
    }
    if (!s.isNull(8)) e.outcome = s.text(8);
    out.push_back(std::move(e));
  }
  return out;
}
}  // namespace

std::vector<Experience> Memory::pendingExperiences() const {
  return readExperiences(*db_,
                         "SELECT id, object, q, centroid_distance, q1, epsilon, generation, contacts, "
                         "outcome FROM experiences WHERE "
                         "consumed_by IS NULL ORDER BY id",
                         dof_, fingertips_);
}

std::vector<Experience> Memory::allExperiences() const {
  return readExperiences(
      *db_,
      "SELECT id, object, q, centroid_distance, q1, epsilon, generation, contacts, outcome FROM "
      "experiences ORDER BY id",
      dof_, fingertips_);
}

void Memory::commitGeneration(const GenerationRecord& r, const Eigen::MatrixXd& M,
                              const std::vector<std::pair<std::string, std::vector<char>>>& models,
                              const std::vector<std::int64_t>& consumed, std::size_t history_samples) {
  if (M.rows() != dof_ || M.cols() == 0 || !M.allFinite())
    throw InvalidArgument(describeMismatch("Memory::commitGeneration manifold",
                                           "a finite " + std::to_string(dof_) + " x N matrix, N >= 1",
                                           std::to_string(M.rows()) + " x " + std::to_string(M.cols())));
  Transaction t(*db_);
  Stmt g(*db_,
         "INSERT INTO generations(generation, created, new_samples, components, bic, experiences, durations, "
         "parameters, figures) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
  g.bind(1, static_cast<std::int64_t>(r.generation))
      .bind(2, now())
      .bind(3, static_cast<std::int64_t>(r.new_samples))
      .bind(4, static_cast<std::int64_t>(r.components))
      .bind(5, std::isfinite(r.bic) ? r.bic : 0.0)
      .bind(6, static_cast<std::int64_t>(r.experiences))
      .bind(7, r.durations.dump())
      .bind(8, r.parameters.dump())
      .bind(9, r.figures.dump())
      .run();
  Stmt m(*db_, "INSERT OR REPLACE INTO manifold(id, generation, rows, cols, data) VALUES (0, ?, ?, ?, ?)");
  m.bind(1, static_cast<std::int64_t>(r.generation))
      .bind(2, static_cast<std::int64_t>(M.rows()))
      .bind(3, static_cast<std::int64_t>(M.cols()))
      .bindBlob(4, M.data(), sizeof(double) * static_cast<std::size_t>(M.size()))
      .run();
  // Evenly spaced columns (M_M is in random order after resampling).
  const auto n = std::min<Eigen::Index>(static_cast<Eigen::Index>(history_samples), M.cols());
  Eigen::MatrixXd H(M.rows(), n);
  for (Eigen::Index i = 0; i < n; ++i) H.col(i) = M.col(i * M.cols() / std::max<Eigen::Index>(n, 1));
  Stmt h(*db_, "INSERT OR REPLACE INTO manifold_history(generation, rows, cols, data) VALUES (?, ?, ?, ?)");
  h.bind(1, static_cast<std::int64_t>(r.generation))
      .bind(2, static_cast<std::int64_t>(H.rows()))
      .bind(3, static_cast<std::int64_t>(H.cols()))
      .bindBlob(4, H.data(), sizeof(double) * static_cast<std::size_t>(H.size()))
      .run();
  Stmt mod(*db_, "INSERT OR REPLACE INTO models(kind, generation, data) VALUES (?, ?, ?)");
  for (const auto& [kind, bytes] : models)
    mod.bind(1, kind)
        .bind(2, static_cast<std::int64_t>(r.generation))
        .bindBlob(3, bytes.data(), bytes.size())
        .run();
  Stmt c(*db_, "UPDATE experiences SET consumed_by = ? WHERE id = ? AND consumed_by IS NULL");
  for (auto id : consumed) c.bind(1, static_cast<std::int64_t>(r.generation)).bind(2, id).run();
  t.commit();
}

std::optional<std::pair<int, std::vector<char>>> Memory::model(const std::string& kind) const {
  Stmt s(*db_, "SELECT generation, data FROM models WHERE kind = ?");
  s.bind(1, kind);
  if (!s.step()) return std::nullopt;
  return std::make_pair(static_cast<int>(s.i64(0)), s.blob(1));
}

void Memory::putModel(const std::string& kind, int generation, const std::vector<char>& bytes) {
  Stmt mod(*db_, "INSERT OR REPLACE INTO models(kind, generation, data) VALUES (?, ?, ?)");
  mod.bind(1, kind)
      .bind(2, static_cast<std::int64_t>(generation))
      .bindBlob(3, bytes.data(), bytes.size())
      .run();
}

namespace {

// SQLite stores NaN as NULL, which the evaluations' REAL NOT NULL columns refuse. An undefined statistic
// (EvaluationRecord) is stored as 0 and read back as NaN by the same rule.
bool qualityUndefined(const EvaluationRecord& e) {
  return e.success_rate == 0;
}
bool timeUndefined(const EvaluationRecord& e) {
  return e.grasps == 0;
}

}  // namespace

void Memory::addEvaluation(const EvaluationRecord& e) {
  auto figure = [&](const char* name, double v, bool may_be_undefined) {
    if (std::isfinite(v)) return v;
    if (may_be_undefined && std::isnan(v)) return 0.0;
    throw InvalidArgument(describeMismatch(
        "evaluation of '" + e.heuristic + "' on '" + e.object + "', generation " +
            std::to_string(e.generation),
        std::string("a finite ") + name + (may_be_undefined ? " (or NaN: none to average)" : ""),
        std::to_string(v)));
  };
  if (!std::isfinite(e.success_rate) || e.success_rate < 0 || e.success_rate > 1 || e.grasps < 0)
    throw InvalidArgument(describeMismatch(
        "evaluation of '" + e.heuristic + "' on '" + e.object + "'",
        "grasps >= 0 and a success rate in [0, 1]",
        std::to_string(e.grasps) + " grasps, success rate " + std::to_string(e.success_rate)));
  const bool q = qualityUndefined(e), t = timeUndefined(e);
  Stmt s(*db_,
         "INSERT OR REPLACE INTO evaluations(generation, object, heuristic, grasps, success_rate, "
         "mean_epsilon_cm, "
         "std_epsilon_cm, mean_q1, std_q1, mean_time_s, std_time_s, extra) VALUES (?,?,?,?,?,?,?,?,?,?,?,?)");
  s.bind(1, static_cast<std::int64_t>(e.generation))
      .bind(2, e.object)
      .bind(3, e.heuristic)
      .bind(4, static_cast<std::int64_t>(e.grasps))
      .bind(5, e.success_rate)
      .bind(6, figure("mean ε", e.mean_epsilon_cm, q))
      .bind(7, figure("ε standard deviation", e.std_epsilon_cm, q))
      .bind(8, figure("mean Q1", e.mean_q1, q))
      .bind(9, figure("Q1 standard deviation", e.std_q1, q))
      .bind(10, figure("mean time", e.mean_time_s, t))
      .bind(11, figure("time standard deviation", e.std_time_s, t))
      .bind(12, e.extra.dump())
      .run();
}

std::vector<EvaluationRecord> Memory::evaluations() const {
  Stmt s(*db_,
         "SELECT generation, object, heuristic, grasps, success_rate, mean_epsilon_cm, std_epsilon_cm, "
         "mean_q1, std_q1, "
         "mean_time_s, std_time_s, extra FROM evaluations ORDER BY generation, object, heuristic");
  std::vector<EvaluationRecord> out;
  while (s.step()) {
    EvaluationRecord e;
    e.generation = static_cast<int>(s.i64(0));
    e.object = s.text(1);
    e.heuristic = s.text(2);
    e.grasps = static_cast<int>(s.i64(3));
    e.success_rate = s.f64(4);
    const bool q = qualityUndefined(e), t = timeUndefined(e);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    e.mean_epsilon_cm = q ? nan : s.f64(5);
    e.std_epsilon_cm = q ? nan : s.f64(6);
    e.mean_q1 = q ? nan : s.f64(7);
    e.std_q1 = q ? nan : s.f64(8);
    e.mean_time_s = t ? nan : s.f64(9);
    e.std_time_s = t ? nan : s.f64(10);
    e.extra = jsonColumn(s.text(11), *db_, "an evaluation's extra figures");
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace tipgrasp::learning
