#pragma once
// PTRM storage in HDF5 (readable with h5py): attributes kind = "ptrm", format_version, robot,
// root, tip, joint_names, orientation_name, orientation (3x3, row-major), edge_radius, seed,
// hull_center, hull_radius, min_height, candidates, consistent_configurations, pruned_edges,
// build_s, checksum (FNV-1a 64 over every dataset and every attribute but build_s); datasets
// positions (nodes x 3), configurations (nodes x dof), edge_offsets (nodes + 1), edge_targets (2 x
// edges).
#include <mobimo/manip/ptrm.hpp>

#include <stdexcept>
#include <string>

namespace mobimo::manip {

/// Unreadable, corrupt (checksum, inconsistent tables), wrong-kind or wrong-version map file;
/// the message names the file.
class PtrmFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

void savePtrm(const PtrmMap& map, const std::string& path);
/// Throws PtrmFileError.
PtrmMap loadPtrm(const std::string& path);

}  // namespace mobimo::manip
