// Names of brains, robots and refs, checked the same way by the server's registry and by a
// robot before it runs a session (a bad --branch is refused at the start, not at the end).
#pragma once

#include <cstddef>
#include <string_view>

namespace flocke {

inline constexpr std::size_t kMaxNameLength = 64;
inline constexpr std::size_t kMaxRefLength = 128;

// Brains, robots and ref path parts: 1-64 of [a-z0-9._-], starting with a letter or digit.
bool is_valid_name(std::string_view name);
// Refs: valid names joined by '/' ("rex-01/42"), kMaxRefLength characters at most.
bool is_valid_ref_name(std::string_view name);

}  // namespace flocke
