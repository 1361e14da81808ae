// Where the wire is unless told otherwise, written once for the server, the robot and the
// CLI: the port and address, the cap on one frame (proto/framing.h's default record), and
// how many stored frames one ReadFrames answer holds.
#pragma once

#include <cstdint>

#include "proto/framing.h"

namespace flocke::wire {

inline constexpr std::uint16_t kDefaultPort = 7433;
inline constexpr const char* kDefaultHost = "127.0.0.1";
// kDefaultHost:kDefaultPort, for messages and option defaults.
inline constexpr const char* kDefaultServer = "127.0.0.1:7433";
inline constexpr std::uint32_t kDefaultMaxFrameBytes = framing::kDefaultMaxRecordBytes;
// ReadFrames: frames an answer holds when the request names no limit, and the most it
// holds (~350 bytes a frame makes 20000 about 7 MB, far under the default frame cap; the
// server also counts bytes, for a smaller max_frame_bytes). A bulk reader asks the most.
inline constexpr std::uint32_t kDefaultReadFrames = 5000;
inline constexpr std::uint32_t kMaxReadFrames = 20000;

}  // namespace flocke::wire
