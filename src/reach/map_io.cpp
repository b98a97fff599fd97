#include <mobimo/reach/map_io.hpp>

#include <hdf5.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>

namespace mobimo::reach {
namespace {

constexpr std::uint64_t kFnvOffset = 1469598103934665603ULL;

void fnv(std::uint64_t& h, const void* data, std::size_t bytes) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < bytes; ++i) {
    h ^= p[i];
    h *= 1099511628211ULL;
  }
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? "," : "") + items[i];
  return out;
}

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  if (text.empty()) return out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(item);
  return out;
}

std::vector<double> transformValues(const core::Transform& t) {
  std::vector<double> v;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) v.push_back(t.rotation(r, c));
  for (int i = 0; i < 3; ++i) v.push_back(t.translation[i]);
  return v;
}

core::Transform transformFrom(const std::vector<double>& v) {
  core::Transform t;
  if (v.size() != 12) return t;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) t.rotation(r, c) = v[static_cast<size_t>(r * 3 + c)];
  for (int i = 0; i < 3; ++i) t.translation[i] = v[static_cast<size_t>(9 + i)];
  return t;
}

// The file seal: HDF5's user block (the first kSealBytes, which libhdf5 skips) holds a magic,
// the file size and an FNV-1a 64 hash of every byte after the block. libhdf5 1.10 is not safe
// against corrupt metadata (fuzz_reach_map: >2 GB allocated while opening, SIGFPE in H5Dread),
// so a reader checks the seal before libhdf5 sees the file: any damaged, truncated or
// unsealed file is refused by mobimo's own code.
constexpr std::size_t kSealBytes = 512;       // the smallest user block HDF5 allows
constexpr std::size_t kSealHeaderBytes = 32;  // magic (16), size (8), hash (8)
constexpr std::array<char, 16> kSealMagic = {'M', 'O', 'B', 'I', 'M', 'O', ' ', 'M',
                                             'A', 'P', ' ', 'S', 'E', 'A', 'L', '\n'};

std::uint64_t readLittleEndian(const char* p) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(p[i]);
  return v;
}

void writeLittleEndian(char* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<char>((v >> (8 * i)) & 0xff);
}

// FNV-1a 64 of every byte of the file after the seal's own 32 bytes: the rest of the user block
// (`block`, already read) and the stream from kSealBytes to its end.
std::uint64_t hashAfterSeal(const std::array<char, kSealBytes>& block, std::istream& in) {
  std::uint64_t h = kFnvOffset;
  fnv(h, block.data() + kSealHeaderBytes, kSealBytes - kSealHeaderBytes);
  std::array<char, 1 << 16> buffer{};
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    fnv(h, buffer.data(), static_cast<std::size_t>(in.gcount()));
  }
  return h;
}

[[noreturn]] void failSeal(const std::string& path, const std::string& what) {
  throw MapFileError(path + ": " + what);
}

template <class T>
hid_t nativeType();
template <>
hid_t nativeType<std::uint8_t>() {
  return H5T_NATIVE_UINT8;
}
template <>
hid_t nativeType<std::uint32_t>() {
  return H5T_NATIVE_UINT32;
}
template <>
hid_t nativeType<std::uint64_t>() {
  return H5T_NATIVE_UINT64;
}
template <>
hid_t nativeType<float>() {
  return H5T_NATIVE_FLOAT;
}
template <>
hid_t nativeType<double>() {
  return H5T_NATIVE_DOUBLE;
}

// Writer and reader with a running checksum; every failure throws naming the file.
class File {
 public:
  File(const std::string& path, bool write) : path_(path) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    if (write) {
      const hid_t create = H5Pcreate(H5P_FILE_CREATE);
      H5Pset_userblock(create, kSealBytes);  // room for the seal (sealMapFile)
      id_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, create, H5P_DEFAULT);
      H5Pclose(create);
      if (id_ < 0) fail("cannot create the file");
    } else {
      verifyMapFileSeal(path);  // before libhdf5 reads a byte of it
      if (H5Fis_hdf5(path.c_str()) <= 0) fail("not an HDF5 file (corrupt or wrong file)");
      id_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
      if (id_ < 0) fail("cannot open the HDF5 file (corrupt?)");
    }
  }
  ~File() { close(); }
  void close() {
    if (id_ >= 0) H5Fclose(id_);
    id_ = -1;
  }
  File(const File&) = delete;
  File& operator=(const File&) = delete;

  [[noreturn]] void fail(const std::string& what) const { throw MapFileError(path_ + ": " + what); }
  std::uint64_t checksum = kFnvOffset;

  template <class T>
  void writeData(const std::string& name, const std::vector<T>& v) {
    fnv(checksum, name.data(), name.size());
    fnv(checksum, v.data(), v.size() * sizeof(T));
    const hsize_t dims[1] = {static_cast<hsize_t>(v.size())};
    const hid_t space = H5Screate_simple(1, dims, nullptr);
    hid_t plist = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_obj_track_times(plist, false);  // no timestamps: the same map gives the same bytes
    if (v.size() > 4096) {
      const hsize_t chunk[1] = {std::min<hsize_t>(v.size(), 1 << 16)};
      H5Pset_chunk(plist, 1, chunk);
      H5Pset_deflate(plist, 4);
    }
    const hid_t set =
        H5Dcreate2(id_, name.c_str(), nativeType<T>(), space, H5P_DEFAULT, plist, H5P_DEFAULT);
    H5Pclose(plist);
    H5Sclose(space);
    if (set < 0) fail("cannot create dataset '" + name + "'");
    const herr_t status =
        v.empty() ? 0 : H5Dwrite(set, nativeType<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Dclose(set);
    if (status < 0) fail("cannot write dataset '" + name + "'");
  }
  void writeText(const std::string& name, const std::string& text) {
    writeData(name, std::vector<std::uint8_t>(text.begin(), text.end()));
  }
  template <class T>
  std::vector<T> readData(const std::string& name) {
    const hid_t set = H5Dopen2(id_, name.c_str(), H5P_DEFAULT);
    if (set < 0) fail("missing dataset '" + name + "' (corrupt or not a mobimo map)");
    const hid_t space = H5Dget_space(set);
    const hssize_t count = H5Sget_simple_extent_npoints(space);
    H5Sclose(space);
    // A corrupt extent must not become a huge allocation: deflate compresses at most 1032:1, so
    // no dataset of this file can hold more than 1032 bytes per byte of the file.
    std::error_code ec;
    const std::uintmax_t file_bytes = std::filesystem::file_size(path_, ec);
    const long double claimed = static_cast<long double>(std::max<hssize_t>(count, 0)) * sizeof(T);
    if (!ec && claimed > 1032.0L * static_cast<long double>(file_bytes) + 4096.0L) {
      H5Dclose(set);
      fail("dataset '" + name + "' claims " + std::to_string(count) + " values, more than a " +
           std::to_string(file_bytes) + "-byte file can hold (corrupt)");
    }
    std::vector<T> v(static_cast<std::size_t>(std::max<hssize_t>(count, 0)));
    const herr_t status =
        v.empty() ? 0 : H5Dread(set, nativeType<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Dclose(set);
    if (status < 0) fail("cannot read dataset '" + name + "' (corrupt file)");
    fnv(checksum, name.data(), name.size());
    fnv(checksum, v.data(), v.size() * sizeof(T));
    return v;
  }
  std::string readText(const std::string& name) {
    const auto bytes = readData<std::uint8_t>(name);
    return std::string(bytes.begin(), bytes.end());
  }

  void attr(const std::string& name, const std::string& value, bool sum = true) {
    if (sum) {
      fnv(checksum, name.data(), name.size());
      fnv(checksum, value.data(), value.size());
    }
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, std::max<std::size_t>(1, value.size()));
    H5Tset_strpad(type, H5T_STR_NULLPAD);
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t a = H5Acreate2(id_, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
    const herr_t status = a < 0 ? -1 : H5Awrite(a, type, value.empty() ? "" : value.c_str());
    if (a >= 0) H5Aclose(a);
    H5Sclose(space);
    H5Tclose(type);
    if (status < 0) fail("cannot write attribute '" + name + "'");
  }
  void attr(const std::string& name, const std::vector<double>& values, bool sum = true) {
    if (sum) {
      fnv(checksum, name.data(), name.size());
      fnv(checksum, values.data(), values.size() * sizeof(double));
    }
    const hsize_t dims[1] = {static_cast<hsize_t>(values.size())};
    const hid_t space =
        values.size() == 1 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, dims, nullptr);
    const hid_t a =
        H5Acreate2(id_, name.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT);
    const herr_t status = a < 0 ? -1 : H5Awrite(a, H5T_NATIVE_DOUBLE, values.data());
    if (a >= 0) H5Aclose(a);
    H5Sclose(space);
    if (status < 0) fail("cannot write attribute '" + name + "'");
  }
  void attr(const std::string& name, double value, bool sum = true) {
    attr(name, std::vector<double>{value}, sum);
  }
  void attrU64(const std::string& name, std::uint64_t value) {
    fnv(checksum, name.data(), name.size());
    fnv(checksum, &value, sizeof value);
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t a =
        H5Acreate2(id_, name.c_str(), H5T_NATIVE_UINT64, space, H5P_DEFAULT, H5P_DEFAULT);
    const herr_t status = a < 0 ? -1 : H5Awrite(a, H5T_NATIVE_UINT64, &value);
    if (a >= 0) H5Aclose(a);
    H5Sclose(space);
    if (status < 0) fail("cannot write attribute '" + name + "'");
  }

  hid_t openAttr(const std::string& name) {
    const hid_t a = H5Aopen(id_, name.c_str(), H5P_DEFAULT);
    if (a < 0) fail("missing attribute '" + name + "' (not a mobimo map?)");
    return a;
  }
  std::string readString(const std::string& name, bool sum = true) {
    const hid_t a = openAttr(name);
    const hid_t type = H5Aget_type(a);
    const std::size_t size = H5Tget_size(type);
    std::string value(size, '\0');
    const hid_t mem = H5Tcopy(H5T_C_S1);
    H5Tset_size(mem, size);
    H5Tset_strpad(mem, H5T_STR_NULLPAD);
    const herr_t status = H5Aread(a, mem, value.data());
    H5Tclose(mem);
    H5Tclose(type);
    H5Aclose(a);
    if (status < 0) fail("cannot read attribute '" + name + "'");
    value.resize(std::strlen(value.c_str()));
    if (sum) {
      fnv(checksum, name.data(), name.size());
      fnv(checksum, value.data(), value.size());
    }
    return value;
  }
  std::vector<double> readDoubles(const std::string& name, bool sum = true) {
    const hid_t a = openAttr(name);
    const hid_t space = H5Aget_space(a);
    const hssize_t count = H5Sget_simple_extent_npoints(space);
    H5Sclose(space);
    if (count > 65536) {  // attributes hold a few numbers; a larger extent is corruption
      H5Aclose(a);
      fail("attribute '" + name + "' claims " + std::to_string(count) + " values (corrupt)");
    }
    std::vector<double> v(static_cast<std::size_t>(std::max<hssize_t>(count, 0)));
    const herr_t status = H5Aread(a, H5T_NATIVE_DOUBLE, v.data());
    H5Aclose(a);
    if (status < 0) fail("cannot read attribute '" + name + "'");
    if (sum) {
      fnv(checksum, name.data(), name.size());
      fnv(checksum, v.data(), v.size() * sizeof(double));
    }
    return v;
  }
  double readDouble(const std::string& name, bool sum = true) {
    const auto v = readDoubles(name, sum);
    if (v.size() != 1) fail("attribute '" + name + "' is not a number");
    return v[0];
  }
  std::uint64_t readU64(const std::string& name, bool sum = true) {
    const hid_t a = openAttr(name);
    std::uint64_t value = 0;
    const herr_t status = H5Aread(a, H5T_NATIVE_UINT64, &value);
    H5Aclose(a);
    if (status < 0) fail("cannot read attribute '" + name + "'");
    if (sum) {
      fnv(checksum, name.data(), name.size());
      fnv(checksum, &value, sizeof value);
    }
    return value;
  }

 private:
  std::string path_;
  hid_t id_ = -1;
};

std::string stepText(const ReachabilityMap& map) {
  std::ostringstream out;
  out.precision(17);
  for (std::size_t i = 0; i < map.joint_names.size(); ++i)
    out << (i ? "," : "") << map.joint_names[i] << "=" << map.steps[i];
  return out.str();
}

void writeMap(File& f, const ReachabilityMap& map, const std::string& kind) {
  f.attrU64("format_version", ReachabilityMap::kFormatVersion);
  f.attr("kind", kind);
  f.attr("robot", map.robot_name);
  f.attr("chain", map.root + "->" + map.tip);
  f.attr("root", map.root);
  f.attr("tip", map.tip);
  f.attr("mode", toString(map.mode));
  f.attr("steps", stepText(map));
  f.attr("voxel_size", map.voxel_size);
  f.attr("orientation_bin", map.orientation_bin);
  f.attr("stability_margin", map.stability_margin);
  f.attr("self_collision", map.self_collision ? 1.0 : 0.0);
  f.attr("stance_frame", map.stance_frame);
  f.attr("swing_sole", map.swing_sole);
  f.attr("swing_root", map.swing_root);
  f.attr("locked", join(map.locked));
  f.attr("joint_names", join(map.joint_names));
  f.attr("swing_joint_names", join(map.swing_joint_names));
  f.attr("urdf_path", map.urdf_path);
  f.attr("swing_offset", transformValues(map.swing_offset));
  f.attr("stance_in_root", transformValues(map.stance_in_root));
  f.attrU64("split", static_cast<std::uint64_t>(map.split));
  f.attrU64("configs_sampled", map.configs_sampled);
  f.attrU64("configs_valid", map.configs_valid);
  f.attrU64("a_sampled", map.a_sampled);
  f.attrU64("b_sampled", map.b_sampled);
  f.attrU64("b_valid", map.b_valid);
  // wall time: information only, outside the checksum (which identifies the content)
  f.attr("build_seconds", map.build_seconds, false);
  f.writeText("urdf", map.urdf_text);
  f.writeText("srdf", map.srdf_text);
  f.writeData("steps", map.steps);
  std::vector<double> values;
  std::vector<std::uint64_t> sizes;
  for (const auto& g : map.grids) {
    values.insert(values.end(), g.begin(), g.end());
    sizes.push_back(g.size());
  }
  f.writeData("grid_values", values);
  f.writeData("grid_sizes", sizes);
  f.writeData("a_samples", map.a_samples);
  f.writeData("a_swing", map.a_swing);
  f.writeData("entry_a", map.entry_a);
  f.writeData("entry_b", map.entry_b);
  f.writeData("entry_w", map.entry_w);
  f.writeData("entry_cell", map.entry_cell);
}

ReachabilityMap readMap(File& f, const std::string& expected_kind) {
  const std::uint64_t version = f.readU64("format_version");
  // version 1 had build_seconds inside the checksum; otherwise the same layout
  // version 1 had build_seconds inside the checksum; otherwise the same layout. (The file seal
  // around the HDF5 file is checked before libhdf5 opens it: an unsealed file never gets here.)
  if (version != static_cast<std::uint64_t>(ReachabilityMap::kFormatVersion) && version != 1)
    f.fail("format version " + std::to_string(version) + ", this build reads versions 1 to " +
           std::to_string(ReachabilityMap::kFormatVersion));
  const std::string kind = f.readString("kind");
  if (kind != expected_kind)
    f.fail(std::string("holds ") + (kind == "irm" ? "an inverse" : "a forward") +
           " reachability map, expected " + (expected_kind == "irm" ? "an inverse" : "a forward") +
           " map (" + expected_kind + ")");
  ReachabilityMap map;
  map.robot_name = f.readString("robot");
  f.readString("chain");
  map.root = f.readString("root");
  map.tip = f.readString("tip");
  try {
    map.mode = reachModeFromString(f.readString("mode"));
  } catch (const std::invalid_argument& e) {
    f.fail(e.what());
  }
  f.readString("steps");
  map.voxel_size = f.readDouble("voxel_size");
  map.orientation_bin = f.readDouble("orientation_bin");
  map.stability_margin = f.readDouble("stability_margin");
  map.self_collision = f.readDouble("self_collision") != 0.0;
  map.stance_frame = f.readString("stance_frame");
  map.swing_sole = f.readString("swing_sole");
  map.swing_root = f.readString("swing_root");
  map.locked = split(f.readString("locked"));
  map.joint_names = split(f.readString("joint_names"));
  map.swing_joint_names = split(f.readString("swing_joint_names"));
  map.urdf_path = f.readString("urdf_path");
  map.swing_offset = transformFrom(f.readDoubles("swing_offset"));
  map.stance_in_root = transformFrom(f.readDoubles("stance_in_root"));
  map.split = static_cast<int>(f.readU64("split"));
  map.configs_sampled = f.readU64("configs_sampled");
  map.configs_valid = f.readU64("configs_valid");
  map.a_sampled = f.readU64("a_sampled");
  map.b_sampled = f.readU64("b_sampled");
  map.b_valid = f.readU64("b_valid");
  map.build_seconds = f.readDouble("build_seconds", version == 1);
  map.urdf_text = f.readText("urdf");
  map.srdf_text = f.readText("srdf");
  map.steps = f.readData<double>("steps");
  const auto values = f.readData<double>("grid_values");
  const auto sizes = f.readData<std::uint64_t>("grid_sizes");
  std::size_t offset = 0;
  for (const std::uint64_t s : sizes) {
    if (offset + s > values.size()) f.fail("grid sizes do not match the grid values (corrupt)");
    map.grids.emplace_back(values.begin() + static_cast<std::ptrdiff_t>(offset),
                           values.begin() + static_cast<std::ptrdiff_t>(offset + s));
    offset += s;
  }
  map.a_samples = f.readData<std::uint64_t>("a_samples");
  map.a_swing = f.readData<double>("a_swing");
  map.entry_a = f.readData<std::uint32_t>("entry_a");
  map.entry_b = f.readData<std::uint32_t>("entry_b");
  map.entry_w = f.readData<float>("entry_w");
  map.entry_cell = f.readData<std::uint64_t>("entry_cell");
  return map;
}

void checkConsistency(File& f, const ReachabilityMap& map) {
  const std::size_t ne = map.entry_w.size();
  if (map.entry_a.size() != ne || map.entry_b.size() != ne || map.entry_cell.size() != ne)
    f.fail("entry arrays differ in length (corrupt)");
  if (map.grids.size() != map.joint_names.size() || map.steps.size() != map.joint_names.size())
    f.fail("joint grids do not match the joint names (corrupt)");
  for (std::size_t e = 0; e < ne; ++e)
    if (map.entry_a[e] >= map.a_samples.size())
      f.fail("entry refers to a missing sample (corrupt)");
}

void finish(File& f, bool write) {
  if (write) {
    f.attrU64("checksum", f.checksum);
  } else {
    const std::uint64_t computed = f.checksum;
    const std::uint64_t stored = f.readU64("checksum", false);
    if (stored != computed) f.fail("checksum mismatch (file is corrupt or was modified)");
  }
}

void refuseShard(const ReachabilityMap& map, const std::string& path) {
  if (map.shard_count > 1)
    throw MapFileError(path + ": shard " + std::to_string(map.shard_index) + " of " +
                       std::to_string(map.shard_count) +
                       " of a map (merge the shards with mergeReachabilityShards first)");
}

}  // namespace

void saveReachabilityMap(const ReachabilityMap& map, const std::string& path) {
  refuseShard(map, path);
  File f(path, true);
  writeMap(f, map, "rm");
  finish(f, true);
  f.close();
  sealMapFile(path);
}

void saveInverseReachabilityMap(const InverseReachabilityMap& irm, const std::string& path) {
  refuseShard(irm.map, path);
  File f(path, true);
  writeMap(f, irm.map, "irm");
  f.attr("tilt_bin", irm.tilt_bin);
  f.writeData("voxel_keys", irm.voxel_keys);
  f.writeData("voxel_begin", irm.voxel_begin);
  f.writeData("bin_keys", irm.bin_keys);
  f.writeData("bin_begin", irm.bin_begin);
  f.writeData("bin_entries", irm.bin_entries);
  finish(f, true);
  f.close();
  sealMapFile(path);
}

ReachabilityMap loadReachabilityMap(const std::string& path) {
  File f(path, false);
  ReachabilityMap map = readMap(f, "rm");
  finish(f, false);
  checkConsistency(f, map);
  return map;
}

InverseReachabilityMap loadInverseReachabilityMap(const std::string& path) {
  File f(path, false);
  InverseReachabilityMap irm;
  irm.map = readMap(f, "irm");
  irm.tilt_bin = f.readDouble("tilt_bin");
  irm.voxel_keys = f.readData<std::uint64_t>("voxel_keys");
  irm.voxel_begin = f.readData<std::uint32_t>("voxel_begin");
  irm.bin_keys = f.readData<std::uint64_t>("bin_keys");
  irm.bin_begin = f.readData<std::uint32_t>("bin_begin");
  irm.bin_entries = f.readData<std::uint32_t>("bin_entries");
  finish(f, false);
  checkConsistency(f, irm.map);
  const std::size_t ne = irm.map.numEntries();
  if (irm.voxel_begin.size() != irm.voxel_keys.size() + 1 ||
      irm.bin_begin.size() != irm.bin_keys.size() + 1 || irm.bin_entries.size() != ne ||
      (ne && (irm.voxel_begin.back() != ne || irm.bin_begin.back() != ne)))
    f.fail("index arrays do not match the entries (corrupt)");
  for (const std::uint32_t e : irm.bin_entries)
    if (e >= ne) f.fail("index refers to a missing entry (corrupt)");
  return irm;
}

void sealMapFile(const std::string& path) {
  std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
  if (!file) failSeal(path, "cannot open the file to seal it");
  std::array<char, kSealBytes> block{};
  file.read(block.data(), static_cast<std::streamsize>(block.size()));
  if (file.gcount() != static_cast<std::streamsize>(block.size()))
    failSeal(path, "shorter than the HDF5 user block of a map file");
  if (std::string_view(block.data(), 8) == std::string_view("\x89HDF\r\n\x1a\n", 8))
    failSeal(path, "has no HDF5 user block to hold the seal");
  const std::uint64_t hash = hashAfterSeal(block, file);
  const std::uint64_t size = std::filesystem::file_size(path);
  std::fill(block.begin(), block.begin() + kSealHeaderBytes, '\0');
  std::copy(kSealMagic.begin(), kSealMagic.end(), block.begin());
  writeLittleEndian(block.data() + 16, size);
  writeLittleEndian(block.data() + 24, hash);
  file.clear();
  file.seekp(0);
  file.write(block.data(), static_cast<std::streamsize>(block.size()));
  if (!file) failSeal(path, "cannot write the seal");
}

void verifyMapFileSeal(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) failSeal(path, "no such file");
  if (std::filesystem::is_directory(path, ec)) failSeal(path, "is a directory, not a map file");
  std::ifstream file(path, std::ios::binary);
  if (!file) failSeal(path, "cannot open the file");
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  std::array<char, kSealBytes> block{};
  file.read(block.data(), static_cast<std::streamsize>(block.size()));
  if (file.gcount() != static_cast<std::streamsize>(block.size()) ||
      !std::equal(kSealMagic.begin(), kSealMagic.end(), block.begin()))
    failSeal(path,
             "no mobimo seal (not a map file, or written before maps were sealed: rebuild it "
             "with mobimo reach build/invert)");
  const std::uint64_t sealed_size = readLittleEndian(block.data() + 16);
  if (ec || sealed_size != size)
    failSeal(path, "is " + std::to_string(size) + " bytes, sealed at " +
                       std::to_string(sealed_size) + " (truncated or extended: corrupt)");
  if (readLittleEndian(block.data() + 24) != hashAfterSeal(block, file))
    failSeal(path,
             "seal mismatch: the file was damaged or modified after it was written "
             "(corrupt)");
}

std::string mapFileKind(const std::string& path) {
  File f(path, false);
  return f.readString("kind", false);
}

std::uint64_t mapFileChecksum(const std::string& path) {
  File f(path, false);
  return f.readU64("checksum", false);
}

}  // namespace mobimo::reach
