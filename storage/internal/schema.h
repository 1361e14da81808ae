// The store's schema and its migrations. PRAGMA user_version holds the schema version;
// each migration takes it one step up inside one transaction.
#pragma once

#include "storage/internal/database.h"

namespace flocke::storage {

inline constexpr int kSchemaVersion = 5;

// Brings the store to kSchemaVersion; a newer store is Error(kSchema).
void migrate(Database& db);

}  // namespace flocke::storage
