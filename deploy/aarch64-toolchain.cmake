# CMake toolchain for the Raspberry Pi 4 (64-bit): aarch64-linux-gnu on a Debian 12 host,
# with the target's libraries installed beside the host's through Debian multiarch
# (`dpkg --add-architecture arm64`, `apt-get install libfoo-dev:arm64`, which land in
# /usr/lib/aarch64-linux-gnu and /usr/include/aarch64-linux-gnu). deploy/build-aarch64.sh
# installs all of it and uses this file:
#   cmake -S . -B build-aarch64 -DCMAKE_TOOLCHAIN_FILE=deploy/aarch64-toolchain.cmake \
#         -DFLOCKE_WITH_MUJOCO=OFF
# Programs that run at build time (protoc) are the host's; the target's programs (tests,
# gtest_discover_tests' listing) run under qemu-aarch64.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(FLOCKE_TARGET_TRIPLET aarch64-linux-gnu)

set(CMAKE_C_COMPILER ${FLOCKE_TARGET_TRIPLET}-gcc)
set(CMAKE_CXX_COMPILER ${FLOCKE_TARGET_TRIPLET}-g++)
# Debian's cross gcc already searches /usr/include/aarch64-linux-gnu and links from
# /usr/lib/aarch64-linux-gnu; CMake's find_* and find_package use the multiarch folders of
# this triplet (and not the host's /usr/lib/x86_64-linux-gnu).
set(CMAKE_LIBRARY_ARCHITECTURE ${FLOCKE_TARGET_TRIPLET})

# Find roots: the cross toolchain's own folder (libc, libstdc++ of the cross gcc) and /,
# where multiarch puts the arm64 libraries (/usr/lib/aarch64-linux-gnu, with their CMake
# configs in /usr/lib/aarch64-linux-gnu/cmake) and the arch-independent headers and configs
# (Eigen, CLI11, nlohmann-json, Boost's headers in /usr/include and /usr/share).
set(CMAKE_FIND_ROOT_PATH /usr/${FLOCKE_TARGET_TRIPLET} /)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)  # protoc and other tools: the host's
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# The host's protoc (protobuf-compiler, the same 3.21 as libprotobuf-dev:arm64).
set(Protobuf_PROTOC_EXECUTABLE /usr/bin/protoc CACHE FILEPATH "protoc of the build host")

# pkg-config: the host's pkgconf, reading the arm64 .pc files only (Debian 12 ships no
# aarch64-linux-gnu-pkg-config wrapper that coexists with the host's pkgconf).
set(ENV{PKG_CONFIG_LIBDIR} /usr/lib/${FLOCKE_TARGET_TRIPLET}/pkgconfig:/usr/share/pkgconfig)
set(ENV{PKG_CONFIG_PATH} "")
set(ENV{PKG_CONFIG_SYSROOT_DIR} "")

# Target programs run under qemu-user: gtest_discover_tests lists the tests with it at build
# time and ctest runs them with it. No -L /usr/aarch64-linux-gnu: the programs find the
# multiarch libc6:arm64's loader (/lib/ld-linux-aarch64.so.1) and libraries, as on the Pi.
# With -L qemu would take the cross toolchain's older ld.so (libc6-arm64-cross 2.36-8) but,
# through ld.so.cache, the multiarch libc.so.6 (2.36-9+deb12u*): a loader and libc of two
# builds, and a program's first pthread_create spins forever.
find_program(FLOCKE_QEMU_AARCH64 qemu-aarch64)
if(FLOCKE_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${FLOCKE_QEMU_AARCH64})
endif()
