#pragma once
// Internal to wearmap_io: one reader and one writer per format, dispatched by cloud_io.cpp.
// Readers get the whole file in memory; they throw wearmap::Error(path [+ ":line" / " byte N"],
// reason). Writers go through AtomicFile: LAS and PLY stream their records in chunks, the other
// formats (PCD, KITTI, CSV) build the file in memory first.
#include <string>
#include <string_view>

#include "wearmap/io/cloud_io.hpp"

namespace wearmap::io {

PointCloud read_pcd(const std::string& path, std::string_view bytes, ReadStats& stats);
void write_pcd(const std::string& path, const PointCloud& cloud, const WriteOptions& options);

PointCloud read_ply(const std::string& path, std::string_view bytes, ReadStats& stats);
void write_ply(const std::string& path, const ChunkedCloud& cloud, const WriteOptions& options);

PointCloud read_las(const std::string& path, std::string_view bytes, ReadStats& stats);
void write_las(const std::string& path, const ChunkedCloud& cloud, const WriteOptions& options);

PointCloud read_kitti(const std::string& path, std::string_view bytes, ReadStats& stats);
void write_kitti(const std::string& path, const PointCloud& cloud, const WriteOptions& options);

PointCloud read_text_cloud(const std::string& path, std::string_view bytes, ReadStats& stats);
void write_text_cloud(const std::string& path, const PointCloud& cloud, const WriteOptions& options);

// Writes bytes to path atomically (temp name + rename).
void commit_bytes(const std::string& path, const std::string& bytes);

}  // namespace wearmap::io
