// The project's one error vocabulary: every error of ours (a bad brain state, file, model,
// drift profile, store operation, or name) is a flocke::Error carrying one ErrorKind and a
// message a person can act on, so the server maps any failure to a wire code with one
// switch (DESIGN.md "Conventions"). It lives in proto/ because every layer links proto.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace flocke {

enum class ErrorKind {
  kInvalidArgument,   // bad input: a name, a value out of range, a state that cannot be a brain
  kNotFound,          // no such brain, version, ref, session, job, file or tensor
  kConflict,          // a compare-and-swap lost, or content that clashes with what is stored
  kCorrupt,           // stored or received bytes that do not verify or do not parse
  kTooLarge,          // over a size limit (a state, a frame, a name)
  kSchema,            // written by a newer flocke (store schema, brain format)
  kIo,                // the file system or SQLite could not read or write
  kUnavailable,       // busy for now (a locked store, a server not reachable yet): the same
                      // call may succeed later, and nothing of it was done
  kLinkLost,          // the link to the server closed or went silent mid-request: it may or
                      // may not have been done; reconnect, then retry what is safe to repeat
  kUnauthenticated,   // no token, or a token nobody holds
  kPermissionDenied,  // the caller's role or grants do not allow this
  kProtocol,          // a peer that does not speak our wire (a bad frame, another version)
  kInternal,          // a failure inside the server that is no error of the request (a bug):
                      // the same call will fail again
};

// "invalid argument", "not found", ...
std::string_view error_kind_name(ErrorKind kind);
// Whether the same call may succeed later (kUnavailable, kLinkLost): a client retries these
// and stops on the others.
bool may_succeed_later(ErrorKind kind);

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  ErrorKind kind() const { return kind_; }

 private:
  ErrorKind kind_;
};

}  // namespace flocke
