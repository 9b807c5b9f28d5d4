# Cross-compiles for a 64-bit Arm Cortex-A core (ARMv8-A, here tuned for the Cortex-A53, the
# smallest common one) with Debian's cross toolchain: apt-get install g++-aarch64-linux-gnu.
# Only the controller builds this way (-DCOPAC_CONTROLLER_ONLY=ON): it needs Eigen, which is
# header-only and taken from the build machine. Run the results with
# qemu-aarch64 -L /usr/aarch64-linux-gnu <binary> (apt-get install qemu-user).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_CXX_FLAGS_INIT "-mcpu=cortex-a53")
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
# Eigen's headers and CMake package are architecture-independent: look on the host too
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64 -L /usr/aarch64-linux-gnu)
