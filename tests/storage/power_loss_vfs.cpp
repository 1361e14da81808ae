// The power-loss VFS: a volatile write cache over the default VFS.
#include "power_loss_vfs.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace flocke::storage::testing {

struct PowerLossVfs::FileState {
  std::string path;
  std::vector<std::uint8_t> image;  // what reads see: the disk plus the cache
  struct Op {
    bool truncate = false;
    std::int64_t offset = 0;  // or the new size, for a truncate
    std::vector<std::uint8_t> bytes;
  };
  std::vector<Op> unsynced;
  std::vector<sqlite3_file*> handles;  // open real handles; synced data goes through one
  sqlite3_file* disk() const { return handles.empty() ? nullptr : handles.back(); }
};

struct PowerLossVfs::File {
  sqlite3_file base;  // must come first: SQLite sees a File as a sqlite3_file
  PowerLossVfs* vfs;
  sqlite3_file* real;                // the default VFS's file (allocated with it)
  std::shared_ptr<FileState> state;  // null for files we only pass through
};

namespace {
constexpr int kSectorBytes = 512;
PowerLossVfs::File* as_file(sqlite3_file* f) { return reinterpret_cast<PowerLossVfs::File*>(f); }
}  // namespace

// The sqlite3_io_methods and sqlite3_vfs callbacks, as static functions with access.
struct Hooks {
  static int close(sqlite3_file* f) {
    PowerLossVfs::File* file = as_file(f);
    if (file->state) {
      std::lock_guard lock(file->vfs->mutex_);
      auto& handles = file->state->handles;
      handles.erase(std::remove(handles.begin(), handles.end(), file->real), handles.end());
    }
    int rc = SQLITE_OK;
    if (file->real->pMethods) rc = file->real->pMethods->xClose(file->real);
    sqlite3_free(file->real);
    file->state.reset();
    return rc;
  }
  static int read(sqlite3_file* f, void* out, int amount, sqlite3_int64 offset) {
    PowerLossVfs::File* file = as_file(f);
    if (!file->state) return file->real->pMethods->xRead(file->real, out, amount, offset);
    std::lock_guard lock(file->vfs->mutex_);
    const auto& image = file->state->image;
    const std::int64_t have = std::max<std::int64_t>(
        0, std::min<std::int64_t>(amount, static_cast<std::int64_t>(image.size()) - offset));
    if (have > 0) std::memcpy(out, image.data() + offset, static_cast<std::size_t>(have));
    if (have < amount) {
      std::memset(static_cast<std::uint8_t*>(out) + have, 0,
                  static_cast<std::size_t>(amount - have));
      return SQLITE_IOERR_SHORT_READ;
    }
    return SQLITE_OK;
  }
  static int write(sqlite3_file* f, const void* data, int amount, sqlite3_int64 offset) {
    PowerLossVfs::File* file = as_file(f);
    if (!file->state) return file->real->pMethods->xWrite(file->real, data, amount, offset);
    PowerLossVfs& vfs = *file->vfs;
    std::lock_guard lock(vfs.mutex_);
    if (vfs.crashed_ || vfs.count_operation()) return SQLITE_IOERR_WRITE;
    if (vfs.write_observer_) vfs.write_observer_(file->state->path);
    auto& image = file->state->image;
    const auto end = static_cast<std::size_t>(offset + amount);
    if (image.size() < end) image.resize(end, 0);
    std::memcpy(image.data() + offset, data, static_cast<std::size_t>(amount));
    const auto* bytes = static_cast<const std::uint8_t*>(data);
    file->state->unsynced.push_back({false, offset, {bytes, bytes + amount}});
    return SQLITE_OK;
  }
  static int truncate(sqlite3_file* f, sqlite3_int64 size) {
    PowerLossVfs::File* file = as_file(f);
    if (!file->state) return file->real->pMethods->xTruncate(file->real, size);
    PowerLossVfs& vfs = *file->vfs;
    std::lock_guard lock(vfs.mutex_);
    if (vfs.crashed_ || vfs.count_operation()) return SQLITE_IOERR_TRUNCATE;
    file->state->image.resize(static_cast<std::size_t>(size), 0);
    file->state->unsynced.push_back({true, size, {}});
    return SQLITE_OK;
  }
  // The cache goes to disk in order; no fsync of the real file is needed for the model.
  static int sync(sqlite3_file* f, int flags) {
    PowerLossVfs::File* file = as_file(f);
    if (!file->state) return file->real->pMethods->xSync(file->real, flags);
    PowerLossVfs& vfs = *file->vfs;
    std::lock_guard lock(vfs.mutex_);
    if (vfs.crashed_ || vfs.count_operation()) return SQLITE_IOERR_FSYNC;
    ++vfs.syncs_;
    return apply(*file->state, file->state->unsynced.size(), false, vfs) ? SQLITE_OK
                                                                         : SQLITE_IOERR_FSYNC;
  }
  // Writes the first `count` unsynced operations to the disk (when `at_random`, each one
  // whole, torn or not at all) and forgets them.
  static bool apply(PowerLossVfs::FileState& s, std::size_t count, bool at_random,
                    PowerLossVfs& vfs) {
    sqlite3_file* disk = s.disk();
    if (!disk) return false;  // every handle closed: the cache is lost at a crash
    bool ok = true;
    for (std::size_t i = 0; i < count; ++i) {
      const auto& op = s.unsynced[i];
      std::size_t keep = op.bytes.size();
      if (at_random) {
        const int fate = static_cast<int>(vfs.rng_() % 3);
        if (fate == 0) {
          ++vfs.dropped_;
          continue;
        }
        if (fate == 1 && !op.truncate) {
          const std::size_t sectors = (op.bytes.size() + kSectorBytes - 1) / kSectorBytes;
          keep = std::min(op.bytes.size(),
                          kSectorBytes * static_cast<std::size_t>(vfs.rng_() % (sectors + 1)));
          ++vfs.torn_;
        }
      }
      if (op.truncate) {
        ok &= disk->pMethods->xTruncate(disk, op.offset) == SQLITE_OK;
      } else if (keep > 0) {
        ok &= disk->pMethods->xWrite(disk, op.bytes.data(), static_cast<int>(keep), op.offset) ==
              SQLITE_OK;
      }
    }
    s.unsynced.erase(s.unsynced.begin(), s.unsynced.begin() + static_cast<std::ptrdiff_t>(count));
    return ok;
  }
  static int file_size(sqlite3_file* f, sqlite3_int64* size) {
    PowerLossVfs::File* file = as_file(f);
    if (!file->state) return file->real->pMethods->xFileSize(file->real, size);
    std::lock_guard lock(file->vfs->mutex_);
    *size = static_cast<sqlite3_int64>(file->state->image.size());
    return SQLITE_OK;
  }
  static int lock(sqlite3_file* f, int level) {
    return as_file(f)->real->pMethods->xLock(as_file(f)->real, level);
  }
  static int unlock(sqlite3_file* f, int level) {
    return as_file(f)->real->pMethods->xUnlock(as_file(f)->real, level);
  }
  static int check_reserved(sqlite3_file* f, int* out) {
    return as_file(f)->real->pMethods->xCheckReservedLock(as_file(f)->real, out);
  }
  // No size hints, chunk sizes or persistent-WAL settings that would reach the real file
  // behind the cache's back.
  static int file_control(sqlite3_file*, int, void*) { return SQLITE_NOTFOUND; }
  static int sector_size(sqlite3_file*) { return kSectorBytes; }
  // No atomic or power-safe writes promised: SQLite must assume the worst.
  static int device_characteristics(sqlite3_file*) { return 0; }
  static int shm_map(sqlite3_file* f, int region, int size, int extend, void volatile** out) {
    return as_file(f)->real->pMethods->xShmMap(as_file(f)->real, region, size, extend, out);
  }
  static int shm_lock(sqlite3_file* f, int offset, int n, int flags) {
    return as_file(f)->real->pMethods->xShmLock(as_file(f)->real, offset, n, flags);
  }
  static void shm_barrier(sqlite3_file* f) {
    as_file(f)->real->pMethods->xShmBarrier(as_file(f)->real);
  }
  static int shm_unmap(sqlite3_file* f, int delete_flag) {
    return as_file(f)->real->pMethods->xShmUnmap(as_file(f)->real, delete_flag);
  }

  static const sqlite3_io_methods kMethods;
  static const sqlite3_io_methods kMethodsWithoutSharedMemory;

  static PowerLossVfs& owner(sqlite3_vfs* v) { return *static_cast<PowerLossVfs*>(v->pAppData); }
  static int open(sqlite3_vfs* v, const char* name, sqlite3_file* f, int flags, int* out_flags) {
    PowerLossVfs& vfs = owner(v);
    auto* file = as_file(f);
    file->base.pMethods = nullptr;
    file->vfs = &vfs;
    file->real = static_cast<sqlite3_file*>(sqlite3_malloc(vfs.real_->szOsFile));
    if (!file->real) return SQLITE_NOMEM;
    std::memset(file->real, 0, static_cast<std::size_t>(vfs.real_->szOsFile));
    new (&file->state) std::shared_ptr<PowerLossVfs::FileState>();
    {
      std::lock_guard lock(vfs.mutex_);
      if (vfs.crashed_) {
        sqlite3_free(file->real);
        return SQLITE_IOERR;
      }
    }
    const int rc = vfs.real_->xOpen(vfs.real_, name, file->real, flags, out_flags);
    if (rc != SQLITE_OK) {
      sqlite3_free(file->real);
      return rc;
    }
    // The main database and its WAL go through the cache; temporary files pass through.
    if (name && (flags & (SQLITE_OPEN_MAIN_DB | SQLITE_OPEN_WAL))) {
      file->state = vfs.state_for(name, file->real);
    }
    file->base.pMethods = vfs.shared_memory_ ? &kMethods : &kMethodsWithoutSharedMemory;
    return SQLITE_OK;
  }
  static int remove(sqlite3_vfs* v, const char* name, int sync_dir) {
    PowerLossVfs& vfs = owner(v);
    std::lock_guard lock(vfs.mutex_);
    if (vfs.crashed_) return SQLITE_IOERR_DELETE;
    vfs.files_.erase(name);
    return vfs.real_->xDelete(vfs.real_, name, sync_dir);
  }
  static int access(sqlite3_vfs* v, const char* name, int flags, int* out) {
    return owner(v).real_->xAccess(owner(v).real_, name, flags, out);
  }
  static int full_pathname(sqlite3_vfs* v, const char* name, int n, char* out) {
    return owner(v).real_->xFullPathname(owner(v).real_, name, n, out);
  }
  static int randomness(sqlite3_vfs* v, int n, char* out) {
    return owner(v).real_->xRandomness(owner(v).real_, n, out);
  }
  static int sleep(sqlite3_vfs* v, int us) { return owner(v).real_->xSleep(owner(v).real_, us); }
  static int current_time(sqlite3_vfs* v, double* out) {
    return owner(v).real_->xCurrentTime(owner(v).real_, out);
  }
  static int last_error(sqlite3_vfs* v, int n, char* out) {
    return owner(v).real_->xGetLastError(owner(v).real_, n, out);
  }
  static int current_time_int64(sqlite3_vfs* v, sqlite3_int64* out) {
    return owner(v).real_->xCurrentTimeInt64(owner(v).real_, out);
  }
};

const sqlite3_io_methods Hooks::kMethods = {
    2,  // version 2: shared memory for WAL, no memory-mapped reads past the cache
    Hooks::close,
    Hooks::read,
    Hooks::write,
    Hooks::truncate,
    Hooks::sync,
    Hooks::file_size,
    Hooks::lock,
    Hooks::unlock,
    Hooks::check_reserved,
    Hooks::file_control,
    Hooks::sector_size,
    Hooks::device_characteristics,
    Hooks::shm_map,
    Hooks::shm_lock,
    Hooks::shm_barrier,
    Hooks::shm_unmap,
    nullptr,
    nullptr};

// Version 1: the same file methods without shared memory, so no WAL.
const sqlite3_io_methods Hooks::kMethodsWithoutSharedMemory = [] {
  sqlite3_io_methods methods = Hooks::kMethods;
  methods.iVersion = 1;
  methods.xShmMap = nullptr;
  methods.xShmLock = nullptr;
  methods.xShmBarrier = nullptr;
  methods.xShmUnmap = nullptr;
  return methods;
}();

PowerLossVfs::PowerLossVfs(std::string name, std::uint64_t seed, bool shared_memory)
    : name_(std::move(name)), shared_memory_(shared_memory), rng_(seed) {
  real_ = sqlite3_vfs_find(nullptr);
  if (!real_) throw std::runtime_error("no default SQLite VFS");
  vfs_.iVersion = 2;
  vfs_.szOsFile = static_cast<int>(sizeof(File));
  vfs_.mxPathname = real_->mxPathname;
  vfs_.zName = name_.c_str();
  vfs_.pAppData = this;
  vfs_.xOpen = Hooks::open;
  vfs_.xDelete = Hooks::remove;
  vfs_.xAccess = Hooks::access;
  vfs_.xFullPathname = Hooks::full_pathname;
  vfs_.xRandomness = Hooks::randomness;
  vfs_.xSleep = Hooks::sleep;
  vfs_.xCurrentTime = Hooks::current_time;
  vfs_.xGetLastError = Hooks::last_error;
  vfs_.xCurrentTimeInt64 = Hooks::current_time_int64;
  if (sqlite3_vfs_register(&vfs_, 0) != SQLITE_OK)
    throw std::runtime_error("cannot register the VFS");
}

PowerLossVfs::~PowerLossVfs() { sqlite3_vfs_unregister(&vfs_); }

void PowerLossVfs::arm(std::int64_t operations) {
  std::lock_guard lock(mutex_);
  countdown_ = std::max<std::int64_t>(1, operations);
}

void PowerLossVfs::on_write(std::function<void(const std::string& path)> observer) {
  std::lock_guard lock(mutex_);
  write_observer_ = std::move(observer);
}

bool PowerLossVfs::count_operation() {
  if (countdown_ < 0 || --countdown_ > 0) return false;
  crash_locked();
  return true;
}

void PowerLossVfs::crash() {
  std::lock_guard lock(mutex_);
  crash_locked();
}

void PowerLossVfs::crash_locked() {
  if (crashed_) return;
  for (auto& [path, state] : files_) {
    Hooks::apply(*state, state->unsynced.size(), true, *this);
  }
  crashed_ = true;
  countdown_ = -1;
}

bool PowerLossVfs::crashed() const {
  std::lock_guard lock(mutex_);
  return crashed_;
}

std::shared_ptr<PowerLossVfs::FileState> PowerLossVfs::state_for(const std::string& path,
                                                                 sqlite3_file* real) {
  std::lock_guard lock(mutex_);
  auto& state = files_[path];
  if (!state) {
    // A file opened for the first time since the last power cycle: the cache holds what
    // the disk holds.
    state = std::make_shared<FileState>();
    state->path = path;
    sqlite3_int64 size = 0;
    real->pMethods->xFileSize(real, &size);
    state->image.resize(static_cast<std::size_t>(size));
    if (size > 0) real->pMethods->xRead(real, state->image.data(), static_cast<int>(size), 0);
  }
  state->handles.push_back(real);
  return state;
}

void PowerLossVfs::reset() {
  std::lock_guard lock(mutex_);
  for (const auto& [path, state] : files_) {
    std::error_code ignored;
    std::filesystem::remove(path + "-shm", ignored);
  }
  files_.clear();
  crashed_ = false;
  countdown_ = -1;
}

}  // namespace flocke::storage::testing
