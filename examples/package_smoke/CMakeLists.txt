# The smallest consumer of an installed balins: a separate CMake project that
# knows nothing of the balins source tree, only the package. CI builds it
# against an install of the Release build and, cross-built, against the
# minimal aarch64 install (tests/embedded_checks.sh):
#   cmake -S examples/package_smoke -B build-smoke -DCMAKE_PREFIX_PATH=<prefix>
cmake_minimum_required(VERSION 3.16)
project(balins_package_smoke LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(balins 0.1 REQUIRED COMPONENTS solver imu)

add_executable(package_smoke main.cpp)
target_compile_options(package_smoke PRIVATE -Wall -Wextra)
target_link_libraries(package_smoke PRIVATE balins::imu balins::solver)
