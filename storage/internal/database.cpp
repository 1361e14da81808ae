// SQLite connection, statements and transactions.
#include "storage/internal/database.h"

#include "proto/error.h"

namespace flocke::storage {

void throw_sqlite(sqlite3* db, std::string_view what) {
  const std::string message = std::string(what) + ": " + (db ? sqlite3_errmsg(db) : "no database");
  switch (db ? sqlite3_errcode(db) & 0xff : SQLITE_ERROR) {
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      throw Error(ErrorKind::kUnavailable, message + " (the store is busy: try again)");
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB: throw Error(ErrorKind::kCorrupt, message);
    default: throw Error(ErrorKind::kIo, message);
  }
}

Statement::Statement(sqlite3* db, std::string_view sql) : db_(db) {
  if (sqlite3_prepare_v2(db, sql.data(), static_cast<int>(sql.size()), &stmt_, nullptr) !=
      SQLITE_OK) {
    throw_sqlite(db, "preparing '" + std::string(sql.substr(0, 60)) + "'");
  }
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

Statement& Statement::bind(int index, std::int64_t value) {
  if (sqlite3_bind_int64(stmt_, index, value) != SQLITE_OK) throw_sqlite(db_, "binding");
  return *this;
}
Statement& Statement::bind(int index, double value) {
  if (sqlite3_bind_double(stmt_, index, value) != SQLITE_OK) throw_sqlite(db_, "binding");
  return *this;
}
Statement& Statement::bind(int index, std::string_view text) {
  if (sqlite3_bind_text(stmt_, index, text.data(), static_cast<int>(text.size()),
                        SQLITE_TRANSIENT) != SQLITE_OK) {
    throw_sqlite(db_, "binding");
  }
  return *this;
}
Statement& Statement::bind_blob(int index, std::span<const std::uint8_t> blob) {
  // A zero-length blob is still a blob, not NULL.
  static const std::uint8_t empty = 0;
  const void* data = blob.empty() ? &empty : blob.data();
  if (sqlite3_bind_blob64(stmt_, index, data, blob.size(), SQLITE_TRANSIENT) != SQLITE_OK)
    throw_sqlite(db_, "binding");
  return *this;
}
Statement& Statement::bind_null(int index) {
  if (sqlite3_bind_null(stmt_, index) != SQLITE_OK) throw_sqlite(db_, "binding");
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  throw_sqlite(db_, "executing");
}

void Statement::run() {
  while (step()) {
  }
}

void Statement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

std::int64_t Statement::column_int(int column) const { return sqlite3_column_int64(stmt_, column); }
double Statement::column_double(int column) const { return sqlite3_column_double(stmt_, column); }
std::string Statement::column_text(int column) const {
  const auto* text = sqlite3_column_text(stmt_, column);
  return text
             ? std::string(reinterpret_cast<const char*>(text), sqlite3_column_bytes(stmt_, column))
             : std::string();
}
std::span<const std::uint8_t> Statement::column_blob_view(int column) const {
  const auto* data = static_cast<const std::uint8_t*>(sqlite3_column_blob(stmt_, column));
  const int size = sqlite3_column_bytes(stmt_, column);
  return data ? std::span<const std::uint8_t>(data, static_cast<std::size_t>(size))
              : std::span<const std::uint8_t>();
}
std::vector<std::uint8_t> Statement::column_blob(int column) const {
  const auto view = column_blob_view(column);
  return {view.begin(), view.end()};
}
bool Statement::column_is_null(int column) const {
  return sqlite3_column_type(stmt_, column) == SQLITE_NULL;
}

Database::Database(const std::filesystem::path& path, bool create, const std::string& vfs)
    : path_(path) {
  const int flags = SQLITE_OPEN_READWRITE | (create ? SQLITE_OPEN_CREATE : 0) | SQLITE_OPEN_NOMUTEX;
  if (sqlite3_open_v2(path.c_str(), &db_, flags, vfs.empty() ? nullptr : vfs.c_str()) !=
      SQLITE_OK) {
    const std::string message = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw Error(ErrorKind::kIo, "cannot open store " + path.string() + ": " + message);
  }
  // Writers wait for each other rather than failing at once.
  sqlite3_busy_timeout(db_, 10000);
  try {
    // journal_mode answers with the mode it is now in; a file system without shared
    // memory, or a read-only folder, may keep another one.
    // A new store gets 1 kB pages: a version's pieces are deltas of 0.5-3 kB, which 4 kB
    // pages left a fifth empty (an old store keeps its page size).
    exec("PRAGMA page_size=1024");
    auto mode = prepare("PRAGMA journal_mode=WAL");
    if (!mode.step() || mode.column_text(0) != "wal") {
      throw Error(ErrorKind::kIo, "cannot open store " + path.string() +
                                                    ": WAL mode did not take (the journal is in " +
                                                    mode.column_text(0) + " mode)");
    }
    // FULL in WAL mode syncs the log at every commit: an acknowledged write is on disk,
    // so it survives a power cut, not only a crash of the process (NORMAL's promise).
    exec("PRAGMA synchronous=FULL");
    exec("PRAGMA foreign_keys=ON");
  } catch (...) {
    // A constructor that throws runs no destructor: close the connection here.
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
}

Database::ThreadUse::ThreadUse(Database& db) : db_(db) {
  const std::thread::id me = std::this_thread::get_id();
  std::thread::id idle{};
  if (!db_.user_.compare_exchange_strong(idle, me) && idle != me) {
    throw Error(ErrorKind::kInvalidArgument, "the store " + db_.path_.string() +
                           " was used from two threads at once through one registry: open one "
                           "BrainRegistry per thread, or take them from a RegistryPool");
  }
  ++db_.use_depth_;
}

Database::ThreadUse::~ThreadUse() {
  if (--db_.use_depth_ == 0) db_.user_.store(std::thread::id{});
}

Database::~Database() {
  cache_.clear();  // statements are finalised before the connection closes
  sqlite3_close(db_);
}

void Database::on_wal_commit(std::function<void(int wal_pages)> hook) {
  wal_hook_ = std::move(hook);
  sqlite3_wal_hook(
      db_,
      [](void* self, sqlite3*, const char*, int pages) {
        static_cast<Database*>(self)->wal_hook_(pages);
        return SQLITE_OK;
      },
      this);
}

void Database::checkpoint_passive() {
  // BUSY: another connection is checkpointing right now, which does the same work.
  const int rc = sqlite3_wal_checkpoint_v2(db_, nullptr, SQLITE_CHECKPOINT_PASSIVE, nullptr, nullptr);
  if (rc != SQLITE_OK && rc != SQLITE_BUSY) throw_sqlite(db_, "checkpoint of the write-ahead log");
}

Database::CachedStatement Database::cached(std::string_view sql) {
  auto it = cache_.find(std::string(sql));
  if (it == cache_.end())
    it = cache_.emplace(std::string(sql), std::make_unique<Statement>(db_, sql)).first;
  it->second->reset();
  return CachedStatement(*it->second);
}

void Database::exec(std::string_view sql) {
  char* error = nullptr;
  if (sqlite3_exec(db_, std::string(sql).c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    sqlite3_free(error);  // sqlite3_errmsg says the same
    throw_sqlite(db_, path_.string() + ": '" + std::string(sql.substr(0, 60)) + "'");
  }
}

ReadTransaction::ReadTransaction(Database& db) : db_(db) { db_.exec("BEGIN"); }

ReadTransaction::~ReadTransaction() {
  sqlite3_exec(db_.handle(), "COMMIT", nullptr, nullptr, nullptr);
}

WriteTransaction::WriteTransaction(Database& db) : db_(db) { db_.exec("BEGIN IMMEDIATE"); }

WriteTransaction::~WriteTransaction() {
  if (!done_) sqlite3_exec(db_.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
}

void WriteTransaction::commit() {
  db_.exec("COMMIT");
  done_ = true;
}

}  // namespace flocke::storage
