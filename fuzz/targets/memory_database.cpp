// A memory database's rows as `--memory FILE` reads them (learning::Memory: the manifold's and the
// experiences' matrices, the generations' and evaluations' JSON text, the stored models). A fresh memory of
// the SDH (in memory) is filled with the input's parts, each after a kPartSeparator:
//   0 manifold: rows, cols (8-byte little-endian integers, missing bytes 0), then the matrix's bytes
//   1 manifold_history of generation 0: the same   2 an experience's q   3 its contacts (empty: NULL)
//   4 its outcome (empty: NULL)   5, 6, 7 generation 0's durations, parameters, figures
//   8 the "forest" model   9 the "rstar" model   10 an evaluation's extra
// then opened again and read through every reader.
#include <sqlite3.h>

#include <cstring>

#include "../fuzz_input.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"
#include "tipgrasp/learning/forest_heuristic.hpp"
#include "tipgrasp/learning/memory.hpp"

namespace {

using namespace tipgrasp;

struct Statement {
  Statement(sqlite3* db, const char* sql) { sqlite3_prepare_v2(db, sql, -1, &s, nullptr); }
  ~Statement() { sqlite3_finalize(s); }
  Statement& blob(int i, const std::string& b) {
    sqlite3_bind_blob64(s, i, b.data(), b.size(), SQLITE_TRANSIENT);
    return *this;
  }
  Statement& text(int i, const std::string& t) {
    sqlite3_bind_text64(s, i, t.data(), t.size(), SQLITE_TRANSIENT, SQLITE_UTF8);
    return *this;
  }
  Statement& optionalBlob(int i, const std::string& b) {
    if (b.empty())
      sqlite3_bind_null(s, i);
    else
      blob(i, b);
    return *this;
  }
  Statement& integer(int i, std::int64_t v) {
    sqlite3_bind_int64(s, i, v);
    return *this;
  }
  void run() { sqlite3_step(s); }
  sqlite3_stmt* s = nullptr;
};

// Rows and columns from the first 16 bytes of a part; the rest is the matrix.
std::int64_t header(const std::string& part, std::size_t at) {
  std::int64_t v = 0;
  if (part.size() > at) std::memcpy(&v, part.data() + at, std::min<std::size_t>(8, part.size() - at));
  return v;
}
std::string payload(const std::string& part) {
  return part.size() > 16 ? part.substr(16) : "";
}

void fill(sqlite3* db, std::vector<std::string> parts) {
  parts.resize(11);
  sqlite3_exec(db, "BEGIN", nullptr, nullptr, nullptr);
  Statement(db, "INSERT INTO manifold VALUES (0, 0, ?, ?, ?)")
      .integer(1, header(parts[0], 0))
      .integer(2, header(parts[0], 8))
      .blob(3, payload(parts[0]))
      .run();
  Statement(db, "INSERT INTO manifold_history VALUES (0, ?, ?, ?)")
      .integer(1, header(parts[1], 0))
      .integer(2, header(parts[1], 8))
      .blob(3, payload(parts[1]))
      .run();
  Statement(
      db,
      "INSERT INTO experiences(object, q, centroid_distance, q1, epsilon, generation, created, contacts, "
      "outcome) VALUES ('box', ?, 0.01, 0.1, 0.001, 0, '2026-12-24', ?, ?)")
      .blob(1, parts[2])
      .optionalBlob(2, parts[3])
      .optionalBlob(3, parts[4])
      .run();
  Statement(db, "INSERT INTO generations VALUES (0, '2026-12-24', 1, 1, 0.0, 1, ?, ?, ?)")
      .text(1, parts[5])
      .text(2, parts[6])
      .text(3, parts[7])
      .run();
  Statement(db, "INSERT INTO models VALUES ('forest', 0, ?)").blob(1, parts[8]).run();
  Statement(db, "INSERT INTO models VALUES ('rstar', 0, ?)").blob(1, parts[9]).run();
  Statement(db, "INSERT INTO evaluations VALUES (0, 'box', 'R', 1, 1, 0, 0, 0.1, 0, 0.01, 0, ?)")
      .text(1, parts[10])
      .run();
  sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto hand = kinematics::HandModel::fromUrdfFile(std::filesystem::path(TIPGRASP_DATA_DIR) /
                                                               "hands" / "sdh" / "sdh.urdf");
  // An in-memory database (a URI, which the memory opens as a file name once URIs are on), kept alive by
  // `holder` from the schema to the readers: no file is written.
  static const bool uris = sqlite3_config(SQLITE_CONFIG_URI, 1) == SQLITE_OK;
  if (!uris) __builtin_trap();
  const std::string file = "file:fuzzed_memory?mode=memory&cache=shared";
  sqlite3* holder = nullptr;
  sqlite3_open_v2(file.c_str(), &holder, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_URI,
                  nullptr);
  learning::Memory::open(file, hand);  // the schema
  fill(holder, fuzz::splitParts(data, size));
  fuzz::refusedOrParsed([&] {
    const auto memory = learning::Memory::open(file, hand);
    if (const auto latest = memory->latestGeneration(); latest && *latest != 0) __builtin_trap();
    // Each reader refuses on its own; the next still runs.
    fuzz::refusedOrParsed([&] { (void)memory->manifold(); });
    fuzz::refusedOrParsed([&] { (void)memory->manifoldHistory(0); });
    fuzz::refusedOrParsed([&] { (void)memory->generations(); });
    fuzz::refusedOrParsed([&] { (void)memory->pendingExperiences(); });
    fuzz::refusedOrParsed([&] { (void)memory->allExperiences(); });
    fuzz::refusedOrParsed([&] { (void)memory->evaluations(); });
    for (const char* kind : {"forest", "rstar"})
      fuzz::refusedOrParsed([&] {
        if (const auto model = memory->model(kind))
          (void)learning::ForestHeuristic::deserialize(hand, model->second);
      });
  });
  sqlite3_close(holder);
  return 0;
}
