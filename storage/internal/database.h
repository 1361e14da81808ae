// A thin RAII layer over SQLite: one connection in WAL mode with synchronous=FULL (a
// commit is on disk before it returns, so an acknowledged write survives a power cut),
// prepared statements, write transactions that take the write lock up front (BEGIN
// IMMEDIATE, so two writers never deadlock on a lock upgrade), and the guard that keeps a
// connection to one thread at a time.
#pragma once

#include <sqlite3.h>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <thread>
#include <unordered_map>
#include <vector>

namespace flocke::storage {

class Statement {
 public:
  Statement(sqlite3* db, std::string_view sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  // Binds by 1-based index; returns *this to chain.
  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, double value);
  Statement& bind(int index, std::string_view text);
  Statement& bind_blob(int index, std::span<const std::uint8_t> blob);
  Statement& bind_null(int index);

  // True while a row is available; false when done. Throws on errors.
  bool step();
  // Runs a statement that returns no rows.
  void run();
  void reset();

  std::int64_t column_int(int column) const;
  double column_double(int column) const;
  std::string column_text(int column) const;
  std::vector<std::uint8_t> column_blob(int column) const;
  std::span<const std::uint8_t> column_blob_view(int column) const;
  bool column_is_null(int column) const;

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

class Database {
 public:
  // Opens (creating if asked) a store file in WAL mode with foreign keys on, through the
  // named SQLite VFS ("" = the default). Error(kIo) if WAL mode does not take.
  Database(const std::filesystem::path& path, bool create, const std::string& vfs = "");
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  void exec(std::string_view sql);
  Statement prepare(std::string_view sql) { return Statement(db_, sql); }
  // A prepared statement kept for reuse: for single-row lookups and inserts on hot paths
  // (never for a query still being iterated when it is fetched again). It is reset when
  // the returned handle goes, so it holds no read snapshot open.
  class CachedStatement {
   public:
    explicit CachedStatement(Statement& statement) : statement_(statement) {}
    ~CachedStatement() { statement_.reset(); }
    CachedStatement(const CachedStatement&) = delete;
    CachedStatement& operator=(const CachedStatement&) = delete;
    Statement* operator->() { return &statement_; }
    Statement& operator*() { return statement_; }

   private:
    Statement& statement_;
  };
  CachedStatement cached(std::string_view sql);
  std::int64_t last_insert_id() const { return sqlite3_last_insert_rowid(db_); }
  int changes() const { return sqlite3_changes(db_); }
  const std::filesystem::path& path() const { return path_; }
  sqlite3* handle() { return db_; }
  // Calls `hook` after every commit of this connection with the log's size in pages, in
  // place of SQLite's own checkpoint at 1000 pages (registry_options.h, on_wal_commit).
  void on_wal_commit(std::function<void(int wal_pages)> hook);
  // Copies what it can of the log into the store file without waiting for any reader or
  // writer (SQLite's PASSIVE checkpoint); Error(kIo) if that fails.
  void checkpoint_passive();

  // Marks the connection as in use by this thread while it lives (nested uses by the same
  // thread are fine). A second thread is refused with Error(kInvalidArgument): a
  // SQLite connection opened without a mutex must never run two calls at once.
  class ThreadUse {
   public:
    explicit ThreadUse(Database& db);
    ~ThreadUse();
    ThreadUse(const ThreadUse&) = delete;
    ThreadUse& operator=(const ThreadUse&) = delete;

   private:
    Database& db_;
  };
  ThreadUse use() { return ThreadUse(*this); }

 private:
  std::atomic<std::thread::id> user_{};
  int use_depth_ = 0;  // touched only by the thread in user_
  sqlite3* db_ = nullptr;
  std::filesystem::path path_;
  std::unordered_map<std::string, std::unique_ptr<Statement>> cache_;
  std::function<void(int)> wal_hook_;
};

// A read transaction: one consistent snapshot, one lock for many statements.
class ReadTransaction {
 public:
  explicit ReadTransaction(Database& db);
  ~ReadTransaction();

 private:
  Database& db_;
};

// A write transaction: BEGIN IMMEDIATE now, ROLLBACK unless commit() was called.
class WriteTransaction {
 public:
  explicit WriteTransaction(Database& db);
  ~WriteTransaction();
  void commit();

 private:
  Database& db_;
  bool done_ = false;
};

// Throws Error(kIo) naming what failed and SQLite's message.
[[noreturn]] void throw_sqlite(sqlite3* db, std::string_view what);

}  // namespace flocke::storage
