# The brain registry: SQLite (WAL, synchronous=FULL), zstd chunks named by SHA-256 (OpenSSL
# libcrypto), nlohmann-json for the JSON it checks, fmt for messages. Depends only on proto/. Its public
# headers are linked into build/include/storage/; internal/ is not, so only storage/'s own
# sources (and tests of internals) can include it.
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(nlohmann_json REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
flocke_link_headers(storage accounts.h brain_registry.h job_queue.h registry_options.h
  registry_pool.h session_log.h)
add_library(flocke_storage STATIC
  accounts.cpp brain_registry.cpp job_queue.cpp registry_maintenance.cpp registry_pool.cpp
  session_log.cpp
  internal/chunk_store.cpp internal/database.cpp internal/lookups.cpp internal/manifest.cpp
  internal/schema.cpp internal/version_content.cpp internal/version_id.cpp
  internal/wal_checkpointer.cpp)
target_include_directories(flocke_storage PUBLIC ${FLOCKE_INCLUDE_DIR} PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(flocke_storage PUBLIC flocke_proto
  PRIVATE SQLite::SQLite3 OpenSSL::Crypto PkgConfig::ZSTD nlohmann_json::nlohmann_json fmt::fmt)
