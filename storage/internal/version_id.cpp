// Version ids.
#include "storage/internal/version_id.h"

#include "storage/internal/chunk_store.h"

namespace flocke::storage {
namespace {

// Free text goes in as <length>:<bytes>, so no message or name can imitate a field.
void put_text(std::string& out, std::string_view text) {
  out += std::to_string(text.size());
  out += ':';
  out += text;
  out += '\n';
}

}  // namespace

std::string commit_version_id(const CommitObject& c) {
  std::string object = "flocke-version-2\n";
  object += "brain ";
  put_text(object, c.brain);
  object += "content ";
  object += c.content_hash;
  object += '\n';
  for (const std::string& p : c.parents) object += "parent " + p + "\n";
  object += "author ";
  object += author_kind_name(c.author.kind);
  object += ' ';
  put_text(object, c.author.name);
  object += "session " + (c.session ? std::to_string(*c.session) : std::string("none")) + "\n";
  object += "message ";
  put_text(object, c.message);
  return to_hex(sha256({reinterpret_cast<const std::uint8_t*>(object.data()), object.size()}));
}

std::string brain_and_manifest_version_id(std::string_view brain,
                                          std::span<const std::uint8_t> manifest) {
  std::vector<std::uint8_t> content(brain.begin(), brain.end());
  content.push_back('\n');
  content.insert(content.end(), manifest.begin(), manifest.end());
  return to_hex(sha256(content));
}

}  // namespace flocke::storage
