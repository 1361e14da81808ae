// Lookups every part of the registry needs: a brain's row id by name, and that a version
// belongs to a brain, each with the error a caller can act on.
#pragma once

#include <cstdint>
#include <string_view>

#include "storage/database.h"

namespace flocke::storage {

// StorageError(kNotFound) naming the brain when there is none of that name.
std::int64_t brain_id_by_name(Database& db, std::string_view brain);
// StorageError(kNotFound) naming the brain and the version when it is not one of its.
void require_version_of(Database& db, std::int64_t brain_id, std::string_view brain, std::string_view version);

}  // namespace flocke::storage
