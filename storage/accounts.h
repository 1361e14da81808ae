// Robots and users: names, roles (admin, robot, viewer) and access tokens. A token is
// shown once, when it is made; the store keeps only its SHA-256.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "proto/error.h"
#include "storage/registry_options.h"

namespace flocke::storage {

class Database;

enum class PrincipalKind { kRobot, kUser };
enum class Role { kAdmin, kRobot, kViewer };
std::string_view role_name(Role role);
Role role_from_name(std::string_view name);  // kInvalidArgument for an unknown role

struct Principal {
  std::string name;
  PrincipalKind kind = PrincipalKind::kUser;
  Role role = Role::kViewer;
  std::int64_t created_unix_ms = 0;
};

class Accounts {
 public:
  // Made by BrainRegistry, on its connection and clock (accounts()).
  Accounts(Database& db, Clock clock) : db_(db), now_(std::move(clock)) {}

  // Adds a robot or user and returns its token (64 hex digits, from OpenSSL's RAND_bytes).
  std::string add(std::string_view name, PrincipalKind kind, Role role);
  // A new token for an existing name; the old one stops working.
  std::string rotate_token(std::string_view name);
  void remove(std::string_view name);
  // Who holds this token, if anyone.
  std::optional<Principal> authenticate(std::string_view token);
  std::vector<Principal> list();
  std::optional<Principal> find(std::string_view name);

  // A robot reaches only the brains it is granted (admins and viewers reach all).
  // Granting twice is a no-op; revoking what was not granted is kNotFound.
  void grant(std::string_view name, std::string_view brain);
  void revoke(std::string_view name, std::string_view brain);
  bool is_granted(std::string_view name, std::string_view brain);
  std::vector<std::string> grants(std::string_view name);  // brain names, sorted

 private:
  Database& db_;
  Clock now_;
};

}  // namespace flocke::storage
