// Lookups and checks every part of the registry needs: a brain's row id by name, that a
// version belongs to a brain, that a name or a JSON text is acceptable, each with the
// error a caller can act on.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "storage/internal/database.h"

namespace flocke::storage {

// Error(kNotFound) naming the brain when there is none of that name.
std::int64_t brain_id_by_name(Database& db, std::string_view brain);
// Error(kNotFound) naming the brain and the version when it is not one of its.
void require_version_of(Database& db, std::int64_t brain_id, std::string_view brain,
                        std::string_view version);
// Error(kInvalidArgument) naming `what` ("brain", "robot", ...) and the rule
// unless is_valid_name(name).
void require_name(std::string_view what, std::string_view name);
// Refs may be paths of names ("rex-01/42"), so a robot\'s branch names its robot.
void require_ref_name(std::string_view what, std::string_view name);
// Error(kInvalidArgument) naming `what` unless `text` parses as one JSON object;
// kTooLarge over `max_bytes`.
void require_json_object(std::string_view what, std::string_view text, std::size_t max_bytes);

}  // namespace flocke::storage
