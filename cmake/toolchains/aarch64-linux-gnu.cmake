# Cross toolchain for the aarch64 onboard computer: Debian's g++-aarch64-linux-gnu with the arm64
# multiarch -dev packages (dpkg --add-architecture arm64; scripts/install-deps --cross).
#
# Debian multiarch needs no separate sysroot: the arm64 libraries live in /usr/lib/aarch64-linux-gnu
# and their CMake/pkg-config files beside them, the headers in /usr/include (arch-independent) and
# /usr/include/aarch64-linux-gnu. CMAKE_LIBRARY_ARCHITECTURE makes find_library/find_package look
# in the arm64 directories; the host's x86_64-linux-gnu ones are never on the search path.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
# Arch-independent config files (Eigen3) live under /usr/share; arch-dependent ones under the
# multiarch directory. Keep CMake from falling back to the host's /usr/lib/x86_64-linux-gnu/cmake.
set(CMAKE_IGNORE_PATH /usr/lib/x86_64-linux-gnu /usr/lib/x86_64-linux-gnu/cmake
                      /usr/include/x86_64-linux-gnu)
# pkg-config must only see the arm64 .pc files (and the arch-independent ones).
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")

# Unit tests run through qemu-user. The executables' interpreter is /lib/ld-linux-aarch64.so.1,
# which libc6:arm64 (multiarch) provides; it finds the arm64 libraries (libstdc++, CppUTest, libccd,
# KDL) in /usr/lib/aarch64-linux-gnu through the host's ld.so.cache. QEMU_LD_PREFIX=/ keeps qemu
# from looking for a separate sysroot.
find_program(IVPF_QEMU_AARCH64 qemu-aarch64 qemu-aarch64-static)
if(IVPF_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${IVPF_QEMU_AARCH64};-L;/)
endif()
