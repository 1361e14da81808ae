// Where the wire is unless told otherwise, written once for the server, the robot and the
// CLI: the port and address, and the cap on one frame (proto/framing.h's default record).
#pragma once

#include <cstdint>

#include "proto/framing.h"

namespace flocke::wire {

inline constexpr std::uint16_t kDefaultPort = 7433;
inline constexpr const char* kDefaultHost = "127.0.0.1";
// kDefaultHost:kDefaultPort, for messages and option defaults.
inline constexpr const char* kDefaultServer = "127.0.0.1:7433";
inline constexpr std::uint32_t kDefaultMaxFrameBytes = framing::kDefaultMaxRecordBytes;

}  // namespace flocke::wire
