# balins_bag: ROS1 bag (format 2.0) reader and writer, message decoders and
# encoders, no ROS. Chunks: none, bz2 (libbz2), lz4 frame format (liblz4).
find_package(BZip2 REQUIRED)
find_library(BALINS_LZ4_LIBRARY lz4 REQUIRED)
find_path(BALINS_LZ4_INCLUDE_DIR lz4frame.h REQUIRED)

add_library(balins_bag
  bag_file.cpp
  bag_reader.cpp
  bag_recovery.cpp
  bag_writer.cpp
  chunk_compress.cpp
  chunk_decompress.cpp
  connection_record.cpp
  imu_decoder.cpp
  livox_decoder.cpp
  message_types.cpp
  message_writers.cpp
  point_time_layout.cpp
  pointcloud2_decoder.cpp
  record_fields.cpp
)
target_include_directories(balins_bag PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_include_directories(balins_bag SYSTEM PRIVATE ${BALINS_LZ4_INCLUDE_DIR})
# liblz4 ships no CMake package on Debian: the build links the library found
# here, an installed balins::bag (static) links -llz4 from the consumer's
# system paths instead of this machine's absolute path.
add_library(balins_lz4 INTERFACE)
target_link_libraries(balins_lz4 INTERFACE $<BUILD_INTERFACE:${BALINS_LZ4_LIBRARY}> $<INSTALL_INTERFACE:lz4>)
# Only header types of imu/ and lidar/ (ImuSample, LidarFrame) and Eigen are
# used, so no engine library is linked: the reader builds without the solver.
target_link_libraries(balins_bag
  PUBLIC Eigen3::Eigen
  PRIVATE BZip2::BZip2 balins_lz4 balins_warnings)
