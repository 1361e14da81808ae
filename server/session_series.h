// A session thinned for charts (ReadSeries): its frames cut into runs of consecutive
// frames, one per pixel column, each column's min, max and first value per run, so a chart
// of a million frames draws from a few thousand numbers and shows every spike.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "proto/api.pb.h"
#include "storage/session_log.h"

namespace flocke::server {

inline constexpr std::uint32_t kDefaultSeriesBuckets = 1000;
inline constexpr std::uint32_t kMaxSeriesBuckets = 4000;

// Every column a Series can hold, in order: the Frame's scalar fields and each element of
// its 12-vectors ("joint_angle_rad[0]" ...).
const std::vector<std::string>& series_column_names();

// Reads `expected_frames` of `session` (its stored count; a live session's later frames
// are left for the next read) page by page and thins them. Error(kInvalidArgument) for
// an unknown column or a bucket count over kMaxSeriesBuckets.
proto::Series read_series(storage::SessionLog& sessions, std::int64_t session,
                          std::uint64_t expected_frames, const proto::ReadSeries& request);

}  // namespace flocke::server
