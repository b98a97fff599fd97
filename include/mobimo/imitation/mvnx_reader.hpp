#pragma once
// MVNX (Xsens MVN Open XML, versions 3 and 4) read as a stream.
//
// The file is read through a fixed buffer (default 1 MiB) by a small XML pull parser, so memory
// stays bounded however long the recording is. Opening reads the header (subject, segments,
// joints, foot-contact definition) and every calibration frame before the first normal frame;
// `next` then yields normal frames one by one.
//
// Per frame it reads `orientation` (w x y z per segment), `position` [m, Z-up], and when present
// `jointAngle` [deg in the file, rad in the frame], `centerOfMass` [m] and `footContacts`
// (heel/toe per foot, in the order of `footContactDefinition`). Other elements are skipped.
// Errors name the file and line: "test.mvnx:1234: frame 17 has 22 segment positions, expected
// 23"; truncated files, NaNs, non-unit quaternions and wrong counts throw MocapError.
//
// Example:
//   mobimo::imitation::MvnxReader reader("walk.mvnx");
//   mobimo::imitation::MocapFrame frame;
//   while (reader.next(frame)) use(frame.segments[0].position);
#include <mobimo/imitation/mocap_frame.hpp>

#include <cstddef>
#include <functional>
#include <memory>
#include <string>

namespace mobimo::imitation {

struct MvnxOptions {
  std::size_t buffer_bytes = std::size_t{1} << 20;  ///< read buffer; bounds the memory used
  bool read_joint_angles = true;                    ///< parse `jointAngle` when present
};

class MvnxReader final : public MocapReader {
 public:
  /// Opens `path` and reads the header and calibration frames; throws MocapError.
  explicit MvnxReader(const std::string& path, MvnxOptions options = {});
  ~MvnxReader() override;
  MvnxReader(const MvnxReader&) = delete;
  MvnxReader& operator=(const MvnxReader&) = delete;

  const MocapMetadata& metadata() const override;
  bool next(MocapFrame& frame) override;
  /// Bytes of the file consumed so far (for progress reports).
  std::size_t bytesRead() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Streams every normal frame of `path` to `on_frame` (the same frame object, refilled); returns
/// the metadata. `on_frame` may return false to stop early.
MocapMetadata readMvnx(const std::string& path,
                       const std::function<bool(const MocapFrame&)>& on_frame,
                       MvnxOptions options = {});

}  // namespace mobimo::imitation
