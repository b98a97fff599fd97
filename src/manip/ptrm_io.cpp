// PTRM <-> HDF5. Every read is checked (sizes, CSR invariants, checksum) so that a corrupt
// file ends in PtrmFileError naming the file, never in a planner reading past an array.
#include <mobimo/manip/ptrm_io.hpp>

#include <hdf5.h>

#include <filesystem>
#include <sstream>

namespace mobimo::manip {
namespace {

// An HDF5 identifier closed by its own close function.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

struct Checksum {
  std::uint64_t value = 1469598103934665603ULL;
  void add(const void* bytes, std::size_t size) {
    const auto* p = static_cast<const unsigned char*>(bytes);
    for (std::size_t i = 0; i < size; ++i) value = (value ^ p[i]) * 1099511628211ULL;
  }
  void add(const std::string& s) { add(s.data(), s.size()); }
};

template <class T>
hid_t typeOf();
template <>
hid_t typeOf<double>() {
  return H5T_NATIVE_DOUBLE;
}
template <>
hid_t typeOf<std::uint32_t>() {
  return H5T_NATIVE_UINT32;
}

class Writer {
 public:
  explicit Writer(const std::string& path)
      : path_(path),
        file_(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose) {
    if (!file_.ok()) throw PtrmFileError(path + ": cannot create the file");
  }
  template <class T>
  void dataset(const std::string& name, const std::vector<T>& values, hsize_t columns) {
    sum.add(name);
    sum.add(values.data(), values.size() * sizeof(T));
    const hsize_t dims[2] = {columns ? values.size() / columns : 0, columns};
    Handle space(H5Screate_simple(2, dims, nullptr), H5Sclose);
    Handle plist(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    H5Pset_obj_track_times(plist.get(), false);  // the same map gives the same bytes
    Handle set(H5Dcreate2(file_.get(), name.c_str(), typeOf<T>(), space.get(), H5P_DEFAULT,
                          plist.get(), H5P_DEFAULT),
               H5Dclose);
    if (!set.ok() || (!values.empty() && H5Dwrite(set.get(), typeOf<T>(), H5S_ALL, H5S_ALL,
                                                  H5P_DEFAULT, values.data()) < 0))
      throw PtrmFileError(path_ + ": cannot write dataset '" + name + "'");
  }
  void text(const std::string& name, const std::string& value, bool summed = true) {
    if (summed) sum.add(name), sum.add(value);
    Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(type.get(), std::max<std::size_t>(1, value.size()));
    H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
    attribute(name, type.get(), H5Screate(H5S_SCALAR), value.empty() ? "" : value.c_str());
  }
  void numbers(const std::string& name, const std::vector<double>& values, bool summed = true) {
    if (summed) sum.add(name), sum.add(values.data(), values.size() * sizeof(double));
    const hsize_t dims[1] = {values.size()};
    attribute(name, H5T_NATIVE_DOUBLE, H5Screate_simple(1, dims, nullptr), values.data());
  }
  void integer(const std::string& name, std::uint64_t value, bool summed = true) {
    if (summed) sum.add(name), sum.add(&value, sizeof value);
    attribute(name, H5T_NATIVE_UINT64, H5Screate(H5S_SCALAR), &value);
  }
  Checksum sum;

 private:
  void attribute(const std::string& name, hid_t type, hid_t space_id, const void* data) {
    Handle space(space_id, H5Sclose);
    Handle a(H5Acreate2(file_.get(), name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
             H5Aclose);
    if (!a.ok() || H5Awrite(a.get(), type, data) < 0)
      throw PtrmFileError(path_ + ": cannot write attribute '" + name + "'");
  }
  std::string path_;
  Handle file_;
};

class Reader {
 public:
  explicit Reader(const std::string& path) : path_(path), file_(open(path), H5Fclose) {}
  [[noreturn]] void fail(const std::string& why) const { throw PtrmFileError(path_ + ": " + why); }

  template <class T>
  std::vector<T> dataset(const std::string& name, hsize_t columns) {
    Handle set(H5Dopen2(file_.get(), name.c_str(), H5P_DEFAULT), H5Dclose);
    if (!set.ok()) fail("missing dataset '" + name + "' (not a PTRM file?)");
    Handle space(H5Dget_space(set.get()), H5Sclose);
    hsize_t dims[2] = {0, 0};
    if (H5Sget_simple_extent_ndims(space.get()) != 2 ||
        H5Sget_simple_extent_dims(space.get(), dims, nullptr) != 2 || dims[1] != columns)
      fail("dataset '" + name + "' has the wrong shape");
    std::vector<T> values(static_cast<std::size_t>(dims[0] * dims[1]));
    if (!values.empty() &&
        H5Dread(set.get(), typeOf<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
      fail("cannot read dataset '" + name + "' (corrupt file)");
    sum.add(name);
    sum.add(values.data(), values.size() * sizeof(T));
    return values;
  }
  std::string text(const std::string& name, bool summed = true) {
    Handle a(openAttribute(name), H5Aclose);
    Handle type(H5Aget_type(a.get()), H5Tclose);
    if (H5Tget_class(type.get()) != H5T_STRING) fail("attribute '" + name + "' is not text");
    std::string value(H5Tget_size(type.get()), '\0');
    if (H5Aread(a.get(), type.get(), value.data()) < 0)
      fail("cannot read attribute '" + name + "'");
    value.resize(value.find('\0') == std::string::npos ? value.size() : value.find('\0'));
    if (summed) sum.add(name), sum.add(value);
    return value;
  }
  std::vector<double> numbers(const std::string& name, std::size_t count, bool summed = true) {
    Handle a(openAttribute(name), H5Aclose);
    Handle space(H5Aget_space(a.get()), H5Sclose);
    if (static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get())) != count)
      fail("attribute '" + name + "' has the wrong size");
    std::vector<double> values(count);
    if (H5Aread(a.get(), H5T_NATIVE_DOUBLE, values.data()) < 0)
      fail("cannot read attribute '" + name + "'");
    if (summed) sum.add(name), sum.add(values.data(), values.size() * sizeof(double));
    return values;
  }
  std::uint64_t integer(const std::string& name, bool summed = true) {
    Handle a(openAttribute(name), H5Aclose);
    std::uint64_t value = 0;
    if (H5Aread(a.get(), H5T_NATIVE_UINT64, &value) < 0)
      fail("cannot read attribute '" + name + "'");
    if (summed) sum.add(name), sum.add(&value, sizeof value);
    return value;
  }
  Checksum sum;

 private:
  hid_t open(const std::string& path) const {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    if (!std::filesystem::exists(path)) fail("no such file");
    if (H5Fis_hdf5(path.c_str()) <= 0) fail("not an HDF5 file (corrupt or wrong file)");
    const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (id < 0) fail("cannot open the HDF5 file (corrupt?)");
    return id;
  }
  hid_t openAttribute(const std::string& name) const {
    const hid_t a = H5Aopen(file_.get(), name.c_str(), H5P_DEFAULT);
    if (a < 0) fail("missing attribute '" + name + "' (not a PTRM file?)");
    return a;
  }
  std::string path_;
  Handle file_;
};

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ",") + n;
  return out;
}

std::vector<std::string> splitNames(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) out.push_back(item);
  return out;
}

std::vector<double> rowMajor(const Eigen::Matrix3d& m) {
  return {m(0, 0), m(0, 1), m(0, 2), m(1, 0), m(1, 1), m(1, 2), m(2, 0), m(2, 1), m(2, 2)};
}

}  // namespace

void savePtrm(const PtrmMap& map, const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  Writer w(path);
  w.text("kind", "ptrm");
  w.integer("format_version", PtrmMap::kFormatVersion);
  w.text("robot", map.robot);
  w.text("root", map.root);
  w.text("tip", map.tip);
  w.text("joint_names", joined(map.joint_names));
  w.text("orientation_name", map.orientation_name);
  w.numbers("orientation", rowMajor(map.orientation));
  w.numbers("edge_radius", {map.edge_radius});
  w.integer("seed", map.seed);
  w.numbers("hull_center", {map.hull_center.x(), map.hull_center.y(), map.hull_center.z()});
  w.numbers("hull_radius", {map.hull_radius});
  w.numbers("min_height", {map.min_height});
  w.integer("candidates", static_cast<std::uint64_t>(map.candidates));
  w.integer("consistent_configurations", map.consistent_configurations ? 1 : 0);
  w.integer("pruned_edges", map.pruned_edges ? 1 : 0);
  w.numbers("build_s", {map.build_s}, false);
  std::vector<double> positions;
  positions.reserve(map.size() * 3);
  for (const auto& p : map.positions) positions.insert(positions.end(), {p.x(), p.y(), p.z()});
  w.dataset("positions", positions, 3);
  w.dataset("configurations", map.configurations, static_cast<hsize_t>(map.dof()));
  w.dataset("edge_offsets", map.offsets, 1);
  w.dataset("edge_targets", map.targets, 1);
  w.integer("checksum", w.sum.value, false);
}

PtrmMap loadPtrm(const std::string& path) {
  Reader r(path);
  if (r.text("kind") != "ptrm") r.fail("not a PTRM file (kind is not 'ptrm')");
  const std::uint64_t version = r.integer("format_version");
  if (version != PtrmMap::kFormatVersion)
    r.fail("format version " + std::to_string(version) + ", this mobimo reads " +
           std::to_string(PtrmMap::kFormatVersion));
  PtrmMap map;
  map.robot = r.text("robot");
  map.root = r.text("root");
  map.tip = r.text("tip");
  map.joint_names = splitNames(r.text("joint_names"));
  if (map.joint_names.empty()) r.fail("no joint names");
  map.orientation_name = r.text("orientation_name");
  const auto o = r.numbers("orientation", 9);
  for (int i = 0; i < 9; ++i) map.orientation(i / 3, i % 3) = o[static_cast<std::size_t>(i)];
  map.edge_radius = r.numbers("edge_radius", 1)[0];
  map.seed = r.integer("seed");
  const auto c = r.numbers("hull_center", 3);
  map.hull_center = {c[0], c[1], c[2]};
  map.hull_radius = r.numbers("hull_radius", 1)[0];
  map.min_height = r.numbers("min_height", 1)[0];
  map.candidates = static_cast<std::int64_t>(r.integer("candidates"));
  map.consistent_configurations = r.integer("consistent_configurations") != 0;
  map.pruned_edges = r.integer("pruned_edges") != 0;
  map.build_s = r.numbers("build_s", 1, false)[0];
  const auto positions = r.dataset<double>("positions", 3);
  map.configurations =
      r.dataset<double>("configurations", static_cast<hsize_t>(map.joint_names.size()));
  map.offsets = r.dataset<std::uint32_t>("edge_offsets", 1);
  map.targets = r.dataset<std::uint32_t>("edge_targets", 1);
  if (r.integer("checksum", false) != r.sum.value)
    r.fail("checksum mismatch (the file is corrupt)");
  const std::size_t n = positions.size() / 3;
  for (std::size_t i = 0; i < n; ++i)
    map.positions.emplace_back(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]);
  // the CSR must index inside the tables, else a query would read out of bounds
  bool consistent = map.configurations.size() == n * map.joint_names.size() &&
                    map.offsets.size() == n + 1 && map.offsets.front() == 0 &&
                    map.offsets.back() == map.targets.size();
  for (std::size_t i = 0; consistent && i < n; ++i)
    consistent = map.offsets[i] <= map.offsets[i + 1];
  for (std::size_t k = 0; consistent && k < map.targets.size(); ++k)
    consistent = map.targets[k] < n;
  if (!consistent) r.fail("inconsistent node and edge tables (corrupt file)");
  return map;
}

}  // namespace mobimo::manip
