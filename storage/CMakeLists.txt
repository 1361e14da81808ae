# The brain registry: SQLite (WAL), zstd chunks named by SHA-256 (OpenSSL libcrypto).
# Depends only on proto/ (BrainState).
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
file(GLOB FLOCKE_STORAGE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(flocke_storage STATIC ${FLOCKE_STORAGE_SOURCES})
target_include_directories(flocke_storage PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flocke_storage PUBLIC flocke_proto SQLite::SQLite3 OpenSSL::Crypto PkgConfig::ZSTD)
