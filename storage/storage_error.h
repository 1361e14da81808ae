// Typed errors of the brain registry: every failure a caller can act on has a kind, and
// the message names the brain, version, ref or file concerned.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace flocke::storage {

enum class StorageErrorKind {
  kInvalidArgument,  // a bad name, an empty state, an unknown author kind
  kNotFound,         // no such brain, version or ref
  kConflict,         // a compare-and-swap lost: the ref is not where the writer expected
  kCorrupt,          // a chunk or manifest that does not verify against its hash
  kTooLarge,         // content over the registry's size limits
  kSchema,           // a store written by a newer flocke, or an unreadable schema
  kIo,               // SQLite could not open, read or write the file
};

std::string_view error_kind_name(StorageErrorKind kind);

class StorageError : public std::runtime_error {
 public:
  StorageError(StorageErrorKind kind, const std::string& message)
      : std::runtime_error(message), kind_(kind) {}
  StorageErrorKind kind() const { return kind_; }

 private:
  StorageErrorKind kind_;
};

}  // namespace flocke::storage
