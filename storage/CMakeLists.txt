# The brain registry: SQLite (WAL), zstd chunks named by SHA-256 (OpenSSL libcrypto).
# Depends only on proto/ (BrainState).
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
add_library(flocke_storage STATIC
  accounts.cpp brain_registry.cpp chunk_store.cpp database.cpp job_queue.cpp lookups.cpp
  manifest.cpp schema.cpp session_log.cpp)
target_include_directories(flocke_storage PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flocke_storage PUBLIC flocke_proto SQLite::SQLite3 OpenSSL::Crypto PkgConfig::ZSTD)
