// The spool's files, read and written as session_spool.h lays them out.
#include "client/lib/session_spool.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <sstream>

#include "client/lib/brain_file.h"
#include "proto/error.h"
#include "proto/framing.h"

namespace flocke::client {
namespace {

std::filesystem::path session_folder(const std::filesystem::path& spool_dir, std::int64_t id) {
  return spool_dir / ("session-" + std::to_string(id));
}

std::string meta_text(const SessionSpool::Meta& m) {
  return m.brain + "\n" + std::to_string(m.session_id) + "\n" + m.start_version + "\n" + m.robot +
         "\n" + m.push_branch + "\n" + m.server + "\n";
}

SessionSpool::Meta parse_meta(const std::string& text, const std::filesystem::path& dir) {
  std::istringstream in(text);
  SessionSpool::Meta m;
  std::string id;
  std::getline(in, m.brain);
  std::getline(in, id);
  std::getline(in, m.start_version);
  std::getline(in, m.robot);
  std::getline(in, m.push_branch);
  std::getline(in, m.server);
  const auto parsed = std::from_chars(id.data(), id.data() + id.size(), m.session_id);
  if (m.brain.empty() || parsed.ec != std::errc() || m.session_id <= 0)
    throw Error(ErrorKind::kCorrupt, dir.string() + "/meta is not a session's spool");
  return m;
}

bool path_exists(const std::filesystem::path& path) {
  std::error_code ec;
  return std::filesystem::exists(path, ec);
}

}  // namespace

SessionSpool::SessionSpool(Env& env, std::filesystem::path folder, Meta meta)
    : env_(&env), folder_(std::move(folder)), meta_(std::move(meta)) {}
SessionSpool::SessionSpool(SessionSpool&&) noexcept = default;
SessionSpool& SessionSpool::operator=(SessionSpool&&) noexcept = default;
SessionSpool::~SessionSpool() = default;

void SessionSpool::lock() {
  lock_ = env_->try_lock(folder_ / "lock");
  if (!lock_) {
    throw Error(ErrorKind::kConflict, "the spool of session " + std::to_string(meta_.session_id) +
                                          " in " + folder_.string() +
                                          " is in use by another flocke-robot");
  }
  log_ = env_->open_append(folder_ / "frames.log");
}

SessionSpool SessionSpool::create(const std::filesystem::path& spool_dir, const Meta& meta,
                                  Env& env) {
  if (spool_dir.empty()) throw Error(ErrorKind::kInvalidArgument, "a session needs a spool folder");
  std::filesystem::create_directories(spool_dir);
  const auto folder = session_folder(spool_dir, meta.session_id);
  if (path_exists(folder)) {
    std::filesystem::rename(
        folder, folder.string() + ".other-" +
                    std::to_string(std::chrono::system_clock::now().time_since_epoch().count()));
  }
  std::filesystem::create_directories(folder);
  SessionSpool spool(env, folder, meta);
  spool.lock();
  env.write_file_durably(folder / "meta", meta_text(meta));
  return spool;
}

SessionSpool SessionSpool::open(const std::filesystem::path& session_dir, Env& env) {
  SessionSpool spool(env, session_dir,
                     parse_meta(env.read_file(session_dir / "meta"), session_dir));
  spool.lock();
  return spool;
}

std::vector<std::filesystem::path> SessionSpool::unfinished(
    const std::filesystem::path& spool_dir) {
  std::vector<std::pair<std::int64_t, std::filesystem::path>> found;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(spool_dir, ec)) {
    const std::string name = entry.path().filename().string();
    std::int64_t id = 0;
    constexpr std::string_view kPrefix = "session-";
    if (!entry.is_directory() || !name.starts_with(kPrefix) || !path_exists(entry.path() / "meta"))
      continue;
    const auto parsed =
        std::from_chars(name.data() + kPrefix.size(), name.data() + name.size(), id);
    if (parsed.ec != std::errc() || parsed.ptr != name.data() + name.size()) continue;  // .other-
    found.emplace_back(id, entry.path());
  }
  std::sort(found.begin(), found.end());
  std::vector<std::filesystem::path> out;
  for (auto& [id, path] : found) out.push_back(std::move(path));
  return out;
}

void SessionSpool::append(const proto::FrameBatch& batch) {
  std::string record;
  framing::append_record(batch, record);
  log_->append(record);
  log_->sync();
}

SessionSpool::Log SessionSpool::read_log() const {
  Log log;
  std::string bytes;
  try {
    bytes = env_->read_file(folder_ / "frames.log");
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::kNotFound) throw;
    return log;
  }
  framing::RecordReader reader;
  reader.feed({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()});
  for (;;) {
    proto::FrameBatch batch;
    try {
      if (!reader.next(batch)) break;  // a record cut short: never sent, dropped
    } catch (const Error&) {
      break;  // a record the cut filled with garbage or zeros ends the log as well
    }
    if (batch.frames_size() == 0) continue;  // a zero header: nothing
    log.next_sequence =
        std::max(log.next_sequence,
                 batch.first_sequence() + static_cast<std::uint64_t>(batch.frames_size()));
    log.batches.push_back(std::move(batch));
  }
  return log;
}

std::uint64_t SessionSpool::acked() const {
  std::uint64_t next = 0;
  try {
    const std::string text = env_->read_file(folder_ / "acked");
    const auto end = text.find('\n');  // a hint cut short has no newline: not trusted
    if (end == std::string::npos) return 0;
    std::from_chars(text.data(), text.data() + end, next);
  } catch (const Error&) {
    return 0;
  }
  return next;
}

void SessionSpool::set_acked(std::uint64_t next_sequence) {
  env_->write_file_quickly(folder_ / "acked", std::to_string(next_sequence) + "\n");
}

std::string SessionSpool::pushed() const {
  if (!path_exists(folder_ / "pushed")) return "";
  std::istringstream in(env_->read_file(folder_ / "pushed"));
  std::string version;
  std::getline(in, version);
  return version;
}

void SessionSpool::set_pushed(const std::string& version) {
  env_->write_file_durably(folder_ / "pushed", version + "\n");
}

void SessionSpool::write_end(const End& end) {
  write_brain_file(folder_ / "end.brain", end.state,
                   *env_);  // refuses what recover() could not push
  env_->write_file_durably(folder_ / "end.meta",
                           std::string(end.aborted ? "1" : "0") + "\n" + end.summary_json + "\n");
}

std::optional<SessionSpool::End> SessionSpool::read_end() const {
  if (!path_exists(folder_ / "end.meta")) return std::nullopt;
  std::istringstream meta(env_->read_file(folder_ / "end.meta"));
  End end;
  std::string aborted;
  std::getline(meta, aborted);
  std::getline(meta, end.summary_json);
  end.aborted = aborted == "1";
  end.state = read_brain_file(folder_ / "end.brain", *env_);
  return end;
}

void SessionSpool::remove() {
  log_.reset();
  lock_.reset();
  env_->remove_all(folder_);
}

}  // namespace flocke::client
