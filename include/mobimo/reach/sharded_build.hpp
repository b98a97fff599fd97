#pragma once
// Multi-process map build without MPI in the library: each of K processes builds one shard (the
// part-A samples ia with ia % K == its index, BuildParams::shard_index/shard_count), turns it
// into bytes, and one process merges the shards into the map a single process would have built,
// entry for entry (the CLI moves the bytes with MPI: `mpirun -n K mobimo reach build ...`).
//
//   BuildParams p = ...; p.shard_index = rank; p.shard_count = size;
//   ReachabilityMap mine = buildReachabilityMap(urdf, p);
//   std::vector<std::string> parts = gatherToRoot(serializeShard(mine));   // transport
//   // on the root:
//   ReachabilityMap map = mergeSerializedShards(parts, mine);  // deserializeShard each, merge
//
// Why the merge is exact: every entry is computed from its own samples only (the swing-leg IK is
// seeded by the sample index), and both reductions of the build use total orders: cells keep
// the highest manipulability, ties broken by (part-A sample, part-B sample); faithful maps sort
// by (cell, part-A sample, part-B sample). Neither depends on who computed an entry or when.
#include <mobimo/reach/reachability_map.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace mobimo::reach {

/// Hash (FNV-1a 64) of everything that defines a map and must agree between shards: robot
/// description, chain, mode, grids, voxel and bin sizes, validity parameters, the part-B table
/// counts.
std::uint64_t shardDefinitionHash(const ReachabilityMap& map);

/// The per-shard part of a map as bytes (same machine architecture on both ends): shard index
/// and count, definition hash, counts, part-A samples, swing solutions, entries, a checksum.
std::string serializeShard(const ReachabilityMap& shard);

/// Rebuild a shard from bytes, taking the definition from `like` (another shard of the same
/// build). Throws std::invalid_argument when the bytes are truncated or corrupt (checksum) or
/// belong to a different map definition.
ReachabilityMap deserializeShard(const std::string& bytes, const ReachabilityMap& like);

/// Merge shards 0..K-1 (any order, each exactly once, all of one build) into the full map:
/// identical to buildReachabilityMap without shards, build_seconds = the longest shard.
/// Throws std::invalid_argument on a missing, duplicate or mismatched shard.
ReachabilityMap mergeReachabilityShards(std::vector<ReachabilityMap> shards);

/// The root's side of the transport: every shard's bytes (any order, its own included) rebuilt
/// with deserializeShard(bytes, like) and merged. Throws std::invalid_argument as both do.
ReachabilityMap mergeSerializedShards(const std::vector<std::string>& parts,
                                      const ReachabilityMap& like);

}  // namespace mobimo::reach
