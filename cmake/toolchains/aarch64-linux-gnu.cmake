# Cross build for 64-bit Arm Linux with Debian's cross compiler (package g++-aarch64-linux-gnu)
# and the arm64 multiarch libraries (libpng-dev:arm64, libjpeg62-turbo-dev:arm64,
# libgtest-dev:arm64). Tests run through qemu-user: ctest prefixes every test command with
# CMAKE_CROSSCOMPILING_EMULATOR. QEMU_CPU in the environment picks the emulated core
# (default "max": NEON + dotprod + fp16; "cortex-a53": NEON only).
#   cmake -S . -B build-aarch64 -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/aarch64-linux-gnu.cmake \
#         -DFFVO_RUNTIME_ONLY=ON
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(FFVO_CROSS_TRIPLE aarch64-linux-gnu)
set(CMAKE_C_COMPILER ${FFVO_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${FFVO_CROSS_TRIPLE}-g++)

# Debian multiarch: the target's headers and libraries live under /usr/include and
# /usr/lib/aarch64-linux-gnu next to the host's, so the search root is / and the multiarch
# directory is chosen by CMAKE_LIBRARY_ARCHITECTURE (set from the compiler's triple).
set(CMAKE_FIND_ROOT_PATH /usr/${FFVO_CROSS_TRIPLE})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)

# -L: where qemu finds the target's dynamic loader (the cross toolchain's, libc6-arm64-cross).
# -E LD_LIBRARY_PATH: the guest loader must also take libc.so.6 from there. Otherwise it finds
# the multiarch libc6:arm64 first (/lib/aarch64-linux-gnu, pulled in by libpng-dev:arm64),
# another Debian revision of glibc than the loader, and the mismatched pair hangs in the first
# pthread_create (seen with qemu 7.2, glibc 2.36-8cross1 vs 2.36-9+deb12u15). libpng, libjpeg
# and zlib still come from the multiarch directory, which the loader searches next.
find_program(FFVO_QEMU_AARCH64 NAMES qemu-aarch64 qemu-aarch64-static)
if(FFVO_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${FFVO_QEMU_AARCH64} -L /usr/${FFVO_CROSS_TRIPLE}
      -E LD_LIBRARY_PATH=/usr/${FFVO_CROSS_TRIPLE}/lib)
endif()
