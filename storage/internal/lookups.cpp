// Shared registry lookups and checks.
#include "storage/internal/lookups.h"

#include <nlohmann/json.hpp>

#include <string>

#include "proto/error.h"
#include "storage/brain_registry.h"

namespace flocke::storage {

std::int64_t brain_id_by_name(Database& db, std::string_view brain) {
  auto q = db.cached("SELECT id FROM brains WHERE name = ?");
  q->bind(1, brain);
  if (!q->step()) {
    throw Error(ErrorKind::kNotFound, "no brain named '" + std::string(brain) + "'");
  }
  return q->column_int(0);
}

void require_version_of(Database& db, std::int64_t brain_id, std::string_view brain,
                        std::string_view version) {
  auto q = db.cached("SELECT 1 FROM versions WHERE id = ? AND brain_id = ?");
  q->bind(1, version).bind(2, brain_id);
  if (!q->step()) {
    throw Error(ErrorKind::kNotFound,
                "brain '" + std::string(brain) + "' has no version " + std::string(version));
  }
}

void require_name(std::string_view what, std::string_view name) {
  if (!is_valid_name(name)) {
    throw Error(ErrorKind::kInvalidArgument,
                std::string(what) + " name '" + std::string(name.substr(0, 80)) +
                    (name.size() > 80 ? "...' " : "' ") +
                    "is not valid: use 1-64 of a-z, 0-9, '.', '_', '-', starting with a "
                    "letter or digit");
  }
}

void require_ref_name(std::string_view what, std::string_view name) {
  if (!is_valid_ref_name(name)) {
    throw Error(ErrorKind::kInvalidArgument,
                std::string(what) + " name '" + std::string(name.substr(0, 140)) +
                    (name.size() > 140 ? "...' " : "' ") +
                    "is not valid: use names of 1-64 of a-z, 0-9, '.', '_', '-' (each "
                    "starting with a letter or digit), joined by '/', 128 at most");
  }
}

void require_json_object(std::string_view what, std::string_view text, std::size_t max_bytes) {
  if (text.size() > max_bytes) {
    throw Error(ErrorKind::kTooLarge, std::string(what) + " of " + std::to_string(text.size()) +
                                          " bytes is over the limit of " +
                                          std::to_string(max_bytes));
  }
  const auto parsed = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (parsed.is_discarded()) {
    throw Error(ErrorKind::kInvalidArgument,
                std::string(what) + " is not valid JSON (it must be one JSON object)");
  }
  if (!parsed.is_object()) {
    throw Error(ErrorKind::kInvalidArgument,
                std::string(what) + " must be a JSON object, not a " + parsed.type_name());
  }
}

}  // namespace flocke::storage
