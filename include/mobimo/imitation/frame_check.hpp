#pragma once
// Plausibility of a motion-capture frame (issue 13): a value can be finite and still be damage,
// a float of 3.4e38 from a corrupt datagram or 1.8e19 from a wrapped integer. Every reader (MVNX,
// BVH, the MXTP decoder) refuses a frame this check rejects: files with a MocapError naming the
// line, live datagrams by dropping them as malformed.
//
//   if (const auto bad = implausibleValue(frame)) throw MocapError(where + ": " + *bad);
#include <mobimo/imitation/mocap_frame.hpp>

#include <optional>
#include <string>

namespace mobimo::imitation {

/// Largest position coordinate a frame may carry [m]. A capture volume, even one referenced to a
/// distant origin, is far smaller.
inline constexpr double kMaxMocapCoordinate = 1.0e4;
/// Largest joint angle a frame may carry [rad] (about 160 turns).
inline constexpr double kMaxMocapJointAngle = 1.0e3;

/// nullopt when every value of `frame` is finite and plausible: positions and centre of mass
/// within kMaxMocapCoordinate, orientations unit quaternions (within 1e-3), joint angles within
/// kMaxMocapJointAngle. Else what is wrong, for a message: "segment 3 position 3.4e+38 m".
std::optional<std::string> implausibleValue(const MocapFrame& frame);

}  // namespace mobimo::imitation
