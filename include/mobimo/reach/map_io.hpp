#pragma once
// Map storage in HDF5 (readable with h5py): attributes robot, chain, root, tip, mode, steps,
// voxel_size, format_version, kind ("rm" or "irm"), checksum (FNV-1a 64 over every dataset and
// the attributes that define the map: not over build_seconds, so equal maps have equal
// checksums whatever the thread or process count; no object timestamps either); datasets for the
// entries, grids, part-A table, the robot description (urdf, srdf as bytes) and, for an IRM, both
// indexes. The whole file is sealed (sealMapFile): readers check the seal before libhdf5 reads it.
#include <mobimo/reach/inverse_reachability_map.hpp>
#include <mobimo/reach/reachability_map.hpp>

#include <stdexcept>
#include <string>

namespace mobimo::reach {

/// Unreadable, corrupt (checksum), wrong-version or wrong-kind map file; names the file.
class MapFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws MapFileError when the map is only a shard of a multi-process build.
void saveReachabilityMap(const ReachabilityMap& map, const std::string& path);
void saveInverseReachabilityMap(const InverseReachabilityMap& irm, const std::string& path);
/// Throws MapFileError (also when the file holds an IRM).
ReachabilityMap loadReachabilityMap(const std::string& path);
/// Throws MapFileError (also when the file holds a forward map).
InverseReachabilityMap loadInverseReachabilityMap(const std::string& path);
/// Writes the seal into the file's 512-byte HDF5 user block: a magic, the file size and an
/// FNV-1a 64 hash of every byte after the block (the save functions call it last).
void sealMapFile(const std::string& path);
/// Throws MapFileError unless the file carries an intact seal (size and hash match). Every
/// reader calls it before libhdf5 opens the file: libhdf5 1.10 is not safe against corrupt
/// metadata, so damaged files must never reach it. A file crafted with a valid seal still does.
void verifyMapFileSeal(const std::string& path);
/// "rm" or "irm"; throws MapFileError.
std::string mapFileKind(const std::string& path);
/// The stored content checksum (not verified: load the map for that); throws MapFileError.
std::uint64_t mapFileChecksum(const std::string& path);

}  // namespace mobimo::reach
