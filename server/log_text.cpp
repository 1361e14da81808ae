// Escaping and bounding client text for the log.
#include "server/log_text.h"

#include <fmt/core.h>

#include <algorithm>

namespace flocke::server {
namespace {

// Length of the well-formed UTF-8 sequence of two or more bytes at text[at], or 0.
std::size_t utf8_sequence(std::string_view text, std::size_t at) {
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(text[i]); };
  const unsigned char lead = byte(at);
  std::size_t length = 0;
  unsigned minimum = 0;
  unsigned code = 0;
  if (lead >= 0xC2 && lead <= 0xDF) {
    length = 2, code = lead & 0x1Fu, minimum = 0x80;
  } else if (lead >= 0xE0 && lead <= 0xEF) {
    length = 3, code = lead & 0x0Fu, minimum = 0x800;
  } else if (lead >= 0xF0 && lead <= 0xF4) {
    length = 4, code = lead & 0x07u, minimum = 0x10000;
  } else {
    return 0;
  }
  if (at + length > text.size()) return 0;
  for (std::size_t i = 1; i < length; ++i) {
    if ((byte(at + i) & 0xC0u) != 0x80u) return 0;
    code = (code << 6) | (byte(at + i) & 0x3Fu);
  }
  // Overlong forms, surrogates, beyond Unicode, and the C1 controls (U+0080-U+009F, which
  // some terminals obey) are escaped like any other odd byte.
  if (code < minimum || (code >= 0xD800 && code <= 0xDFFF) || code > 0x10FFFF) return 0;
  if (code >= 0x80 && code <= 0x9F) return 0;
  return length;
}

}  // namespace

std::string log_text(std::string_view text, std::size_t max_bytes) {
  const std::size_t kept = std::min(text.size(), max_bytes);
  std::string out;
  out.reserve(kept + 16);
  for (std::size_t i = 0; i < kept;) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7F && c != '\\') {
      out += static_cast<char>(c);
      ++i;
      continue;
    }
    if (c >= 0x80) {
      if (const std::size_t n = utf8_sequence(text, i); n > 0 && i + n <= kept) {
        out.append(text.substr(i, n));
        i += n;
        continue;
      }
    }
    switch (c) {
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default: out += fmt::format("\\x{:02x}", c);
    }
    ++i;
  }
  if (kept < text.size()) out += fmt::format("... ({} bytes)", text.size());
  return out;
}

}  // namespace flocke::server
