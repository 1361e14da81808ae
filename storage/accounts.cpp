// Robots, users and hashed tokens.
#include "storage/accounts.h"

#include <openssl/rand.h>

#include <array>

#include "storage/brain_registry.h"
#include "storage/internal/chunk_store.h"
#include "storage/internal/database.h"
#include "storage/internal/lookups.h"

namespace flocke::storage {
namespace {

std::string new_token() {
  std::array<std::uint8_t, 32> bytes{};
  if (RAND_bytes(bytes.data(), static_cast<int>(bytes.size())) != 1) {
    throw Error(ErrorKind::kIo, "no random bytes for a token (OpenSSL RAND_bytes)");
  }
  return to_hex(bytes);
}

ChunkHash token_hash(std::string_view token) {
  return sha256({reinterpret_cast<const std::uint8_t*>(token.data()), token.size()});
}

Principal read_principal(Statement& q) {
  return Principal{q.column_text(0),
                   q.column_text(1) == "robot" ? PrincipalKind::kRobot : PrincipalKind::kUser,
                   role_from_name(q.column_text(2)), q.column_int(3)};
}
Error no_principal(std::string_view name) {
  return Error(ErrorKind::kNotFound, "no robot or user named '" + std::string(name) + "'");
}

}  // namespace

std::string_view role_name(Role role) {
  switch (role) {
    case Role::kAdmin: return "admin";
    case Role::kRobot: return "robot";
    case Role::kViewer: return "viewer";
  }
  return "?";
}

Role role_from_name(std::string_view name) {
  for (Role r : {Role::kAdmin, Role::kRobot, Role::kViewer}) {
    if (role_name(r) == name) return r;
  }
  throw Error(ErrorKind::kInvalidArgument,
              "unknown role '" + std::string(name) + "' (admin, robot, viewer)");
}

std::string Accounts::add(std::string_view name, PrincipalKind kind, Role role) {
  const auto use = db_.use();
  require_name("robot or user", name);
  WriteTransaction tx(db_);
  auto exists = db_.prepare("SELECT 1 FROM principals WHERE name = ?");
  exists.bind(1, name);
  if (exists.step())
    throw Error(ErrorKind::kConflict, "'" + std::string(name) + "' already exists");
  const std::string token = new_token();
  auto q = db_.prepare(
      "INSERT INTO principals (name, kind, role, token_hash, created_ms) VALUES (?, ?, ?, ?, ?)");
  q.bind(1, name)
      .bind(2, kind == PrincipalKind::kRobot ? "robot" : "user")
      .bind(3, role_name(role));
  q.bind_blob(4, token_hash(token)).bind(5, now_()).run();
  tx.commit();
  return token;
}

std::string Accounts::rotate_token(std::string_view name) {
  const auto use = db_.use();
  require_name("robot or user", name);
  WriteTransaction tx(db_);
  const std::string token = new_token();
  auto q = db_.prepare("UPDATE principals SET token_hash = ? WHERE name = ?");
  q.bind_blob(1, token_hash(token)).bind(2, name).run();
  if (db_.changes() != 1)
    throw Error(ErrorKind::kNotFound, "no robot or user named '" + std::string(name) + "'");
  tx.commit();
  return token;
}

void Accounts::remove(std::string_view name) {
  const auto use = db_.use();
  require_name("robot or user", name);
  WriteTransaction tx(db_);
  auto q = db_.prepare("DELETE FROM principals WHERE name = ?");
  q.bind(1, name).run();
  if (db_.changes() != 1)
    throw Error(ErrorKind::kNotFound, "no robot or user named '" + std::string(name) + "'");
  tx.commit();
}

std::optional<Principal> Accounts::authenticate(std::string_view token) {
  const auto use = db_.use();
  if (token.empty()) return std::nullopt;
  auto q = db_.prepare("SELECT name, kind, role, created_ms FROM principals WHERE token_hash = ?");
  q.bind_blob(1, token_hash(token));
  if (!q.step()) return std::nullopt;
  return read_principal(q);
}

std::optional<Principal> Accounts::find(std::string_view name) {
  const auto use = db_.use();
  auto q = db_.prepare("SELECT name, kind, role, created_ms FROM principals WHERE name = ?");
  q.bind(1, name);
  if (!q.step()) return std::nullopt;
  return read_principal(q);
}

void Accounts::grant(std::string_view name, std::string_view brain) {
  const auto use = db_.use();
  require_name("robot or user", name);
  require_name("brain", brain);
  WriteTransaction tx(db_);
  auto exists = db_.prepare("SELECT 1 FROM principals WHERE name = ?");
  exists.bind(1, name);
  if (!exists.step()) throw no_principal(name);
  const std::int64_t brain_id = brain_id_by_name(db_, brain);
  auto q = db_.prepare(
      "INSERT OR IGNORE INTO grants (principal, brain_id, created_ms) VALUES (?, ?, ?)");
  q.bind(1, name).bind(2, brain_id).bind(3, now_()).run();
  tx.commit();
}

void Accounts::revoke(std::string_view name, std::string_view brain) {
  const auto use = db_.use();
  require_name("robot or user", name);
  require_name("brain", brain);
  WriteTransaction tx(db_);
  const std::int64_t brain_id = brain_id_by_name(db_, brain);
  auto q = db_.prepare("DELETE FROM grants WHERE principal = ? AND brain_id = ?");
  q.bind(1, name).bind(2, brain_id).run();
  if (db_.changes() != 1) {
    throw Error(ErrorKind::kNotFound,
                "'" + std::string(name) + "' has no grant on brain '" + std::string(brain) + "'");
  }
  tx.commit();
}

bool Accounts::is_granted(std::string_view name, std::string_view brain) {
  const auto use = db_.use();
  auto q = db_.cached(
      "SELECT 1 FROM grants g JOIN brains b ON b.id = g.brain_id WHERE g.principal = ? AND "
      "b.name = ?");
  q->bind(1, name).bind(2, brain);
  return q->step();
}

std::vector<std::string> Accounts::grants(std::string_view name) {
  const auto use = db_.use();
  auto q = db_.prepare(
      "SELECT b.name FROM grants g JOIN brains b ON b.id = g.brain_id WHERE g.principal = ? "
      "ORDER BY b.name");
  q.bind(1, name);
  std::vector<std::string> out;
  while (q.step()) out.push_back(q.column_text(0));
  return out;
}

std::vector<Principal> Accounts::list() {
  const auto use = db_.use();
  auto q = db_.prepare("SELECT name, kind, role, created_ms FROM principals ORDER BY name");
  std::vector<Principal> out;
  while (q.step()) out.push_back(read_principal(q));
  return out;
}

}  // namespace flocke::storage
