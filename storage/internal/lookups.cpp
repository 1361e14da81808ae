// Shared registry lookups.
#include "storage/lookups.h"

#include <chrono>
#include <string>

#include "storage/brain_registry.h"
#include "storage/storage_error.h"

namespace flocke::storage {

std::int64_t brain_id_by_name(Database& db, std::string_view brain) {
  auto q = db.cached("SELECT id FROM brains WHERE name = ?");
  q->bind(1, brain);
  if (!q->step())
    throw StorageError(StorageErrorKind::kNotFound, "no brain named '" + std::string(brain) + "'");
  return q->column_int(0);
}

void require_version_of(Database& db, std::int64_t brain_id, std::string_view brain,
                        std::string_view version) {
  auto q = db.cached("SELECT 1 FROM versions WHERE id = ? AND brain_id = ?");
  q->bind(1, version).bind(2, brain_id);
  if (!q->step()) {
    throw StorageError(StorageErrorKind::kNotFound,
                       "brain '" + std::string(brain) + "' has no version " + std::string(version));
  }
}

void require_name(std::string_view what, std::string_view name) {
  if (!is_valid_name(name)) {
    throw StorageError(
        StorageErrorKind::kInvalidArgument,
        std::string(what) + " name '" + std::string(name) +
            "' is not valid: use 1-64 of a-z, 0-9, '.', '_', '-', starting with a letter or digit");
  }
}

void require_json_object(std::string_view what, std::string_view text) {
  if (text.empty() || text.front() != '{' || text.back() != '}') {
    throw StorageError(StorageErrorKind::kInvalidArgument, std::string(what) + " is a JSON object");
  }
}

std::int64_t now_unix_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace flocke::storage
