# Embedding example with recorded data: a separate CMake project that reads a
# ROS1 bag through the optional balins::bag component of the installed
# package (present when balins was built with its tools; the minimal
# configuration has none) and feeds it to balins::core.
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/path/to/balins/prefix
#   cmake --build build && ./build/replay_bag tests/data/rosbag/sim_campus_spinning.bag \
#       tests/data/rosbag/sim_campus_spinning.groundtruth.txt
cmake_minimum_required(VERSION 3.16)
project(balins_replay_bag LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(balins 0.1 REQUIRED COMPONENTS core bag)

add_executable(replay_bag main.cpp truth_trajectory.cpp)
target_compile_options(replay_bag PRIVATE -Wall -Wextra)
target_link_libraries(replay_bag PRIVATE balins::core balins::bag)
