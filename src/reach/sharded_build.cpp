#include <mobimo/reach/sharded_build.hpp>

#include <algorithm>
#include <cstring>
#include <numeric>
#include <stdexcept>

namespace mobimo::reach {
namespace {

constexpr char kMagic[16] = "mobimo-rm-shard";  // 15 characters and the terminating zero
constexpr std::uint32_t kShardFormat = 1;

struct Fnv {
  std::uint64_t h = 1469598103934665603ULL;
  void add(const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < bytes; ++i) {
      h ^= p[i];
      h *= 1099511628211ULL;
    }
  }
  template <class T>
  void value(const T& v) {
    add(&v, sizeof v);
  }
  void text(const std::string& s) {
    value(static_cast<std::uint64_t>(s.size()));
    add(s.data(), s.size());
  }
  template <class T>
  void array(const std::vector<T>& v) {
    value(static_cast<std::uint64_t>(v.size()));
    add(v.data(), v.size() * sizeof(T));
  }
  void transform(const core::Transform& t) {
    add(t.rotation.data(), 9 * sizeof(double));
    add(t.translation.data(), 3 * sizeof(double));
  }
};

class Writer {
 public:
  template <class T>
  void value(const T& v) {
    const auto* p = reinterpret_cast<const char*>(&v);
    bytes_.append(p, sizeof v);
  }
  template <class T>
  void array(const std::vector<T>& v) {
    value(static_cast<std::uint64_t>(v.size()));
    bytes_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  std::string finish() {
    Fnv sum;
    sum.add(bytes_.data(), bytes_.size());
    value(sum.h);
    return std::move(bytes_);
  }
  void raw(const char* data, std::size_t n) { bytes_.append(data, n); }

 private:
  std::string bytes_;
};

class Reader {
 public:
  explicit Reader(const std::string& bytes) : bytes_(bytes) {
    if (bytes_.size() < sizeof(kMagic) + sizeof(std::uint64_t) ||
        std::memcmp(bytes_.data(), kMagic, sizeof(kMagic)) != 0)
      fail("not a map shard");
    Fnv sum;
    sum.add(bytes_.data(), bytes_.size() - sizeof(std::uint64_t));
    std::uint64_t stored = 0;
    std::memcpy(&stored, bytes_.data() + bytes_.size() - sizeof stored, sizeof stored);
    if (stored != sum.h) fail("checksum mismatch (corrupt transfer)");
    end_ = bytes_.size() - sizeof stored;
    at_ = sizeof(kMagic);
  }
  template <class T>
  T value() {
    T v{};
    need(sizeof v);
    std::memcpy(&v, bytes_.data() + at_, sizeof v);
    at_ += sizeof v;
    return v;
  }
  template <class T>
  std::vector<T> array() {
    const auto n = value<std::uint64_t>();
    if (n > (end_ - at_) / sizeof(T)) fail("truncated array");
    std::vector<T> v(static_cast<std::size_t>(n));
    if (n) std::memcpy(v.data(), bytes_.data() + at_, v.size() * sizeof(T));
    at_ += v.size() * sizeof(T);
    return v;
  }
  void done() const {
    if (at_ != end_) fail("trailing bytes");
  }
  [[noreturn]] static void fail(const std::string& what) {
    throw std::invalid_argument("map shard: " + what);
  }

 private:
  void need(std::size_t n) const {
    if (end_ - at_ < n) fail("truncated");
  }
  const std::string& bytes_;
  std::size_t at_ = 0, end_ = 0;
};

/// Sort entry indices of a merged map: keep-best maps keep one entry per cell (highest w, then
/// lowest part-A, part-B sample), faithful maps all, by (cell, part-A, part-B).
void orderEntries(ReachabilityMap& map) {
  const std::size_t ne = map.numEntries();
  std::vector<std::size_t> order(ne);
  std::iota(order.begin(), order.end(), std::size_t{0});
  const bool keep_best = map.orientation_bin > 0.0;
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    if (map.entry_cell[x] != map.entry_cell[y]) return map.entry_cell[x] < map.entry_cell[y];
    if (keep_best && map.entry_w[x] != map.entry_w[y]) return map.entry_w[x] > map.entry_w[y];
    if (map.entry_a[x] != map.entry_a[y]) return map.entry_a[x] < map.entry_a[y];
    return map.entry_b[x] < map.entry_b[y];
  });
  if (keep_best) {
    order.erase(std::unique(order.begin(), order.end(),
                            [&](std::size_t x, std::size_t y) {
                              return map.entry_cell[x] == map.entry_cell[y];
                            }),
                order.end());
  }
  const auto permute = [&](auto& v) {
    std::remove_reference_t<decltype(v)> out;
    out.reserve(order.size());
    for (const std::size_t i : order) out.push_back(v[i]);
    v.swap(out);
  };
  permute(map.entry_cell);
  permute(map.entry_a);
  permute(map.entry_b);
  permute(map.entry_w);
}

}  // namespace

std::uint64_t shardDefinitionHash(const ReachabilityMap& map) {
  Fnv f;
  for (const std::string* s :
       {&map.robot_name, &map.urdf_path, &map.urdf_text, &map.srdf_text, &map.root, &map.tip,
        &map.stance_frame, &map.swing_sole, &map.swing_root})
    f.text(*s);
  f.value(static_cast<int>(map.mode));
  for (const std::string& s : map.locked) f.text(s);
  f.value(map.voxel_size);
  f.value(map.orientation_bin);
  f.value(map.stability_margin);
  f.value(map.self_collision);
  f.transform(map.swing_offset);
  f.transform(map.stance_in_root);
  for (const std::string& s : map.joint_names) f.text(s);
  f.array(map.steps);
  for (const auto& g : map.grids) f.array(g);
  f.value(map.split);
  for (const std::string& s : map.swing_joint_names) f.text(s);
  f.value(map.b_sampled);
  f.value(map.b_valid);
  f.value(map.shard_count);
  return f.h;
}

std::string serializeShard(const ReachabilityMap& shard) {
  Writer w;
  w.raw(kMagic, sizeof(kMagic));
  w.value(kShardFormat);
  w.value(static_cast<std::int32_t>(shard.shard_index));
  w.value(static_cast<std::int32_t>(shard.shard_count));
  w.value(shardDefinitionHash(shard));
  w.value(shard.configs_sampled);
  w.value(shard.configs_valid);
  w.value(shard.a_sampled);
  w.value(shard.build_seconds);
  w.array(shard.a_samples);
  w.array(shard.a_swing);
  w.array(shard.entry_a);
  w.array(shard.entry_b);
  w.array(shard.entry_w);
  w.array(shard.entry_cell);
  return w.finish();
}

ReachabilityMap deserializeShard(const std::string& bytes, const ReachabilityMap& like) {
  Reader r(bytes);
  if (r.value<std::uint32_t>() != kShardFormat) Reader::fail("unknown shard format");
  ReachabilityMap shard = like;
  shard.shard_index = r.value<std::int32_t>();
  shard.shard_count = r.value<std::int32_t>();
  if (shard.shard_count != like.shard_count ||
      r.value<std::uint64_t>() != shardDefinitionHash(like))
    Reader::fail("shard " + std::to_string(shard.shard_index) +
                 " was built from a different robot, chain or parameters");
  shard.configs_sampled = r.value<std::uint64_t>();
  shard.configs_valid = r.value<std::uint64_t>();
  shard.a_sampled = r.value<std::uint64_t>();
  shard.build_seconds = r.value<double>();
  shard.a_samples = r.array<std::uint64_t>();
  shard.a_swing = r.array<double>();
  shard.entry_a = r.array<std::uint32_t>();
  shard.entry_b = r.array<std::uint32_t>();
  shard.entry_w = r.array<float>();
  shard.entry_cell = r.array<std::uint64_t>();
  r.done();
  const std::size_t ne = shard.entry_w.size();
  if (shard.entry_a.size() != ne || shard.entry_b.size() != ne || shard.entry_cell.size() != ne ||
      shard.a_swing.size() != shard.a_samples.size() * shard.swing_joint_names.size())
    Reader::fail("array lengths disagree");
  for (const std::uint32_t a : shard.entry_a)
    if (a >= shard.a_samples.size()) Reader::fail("entry refers to a missing sample");
  return shard;
}

ReachabilityMap mergeReachabilityShards(std::vector<ReachabilityMap> shards) {
  if (shards.empty()) throw std::invalid_argument("merge of no map shards");
  const int count = shards.front().shard_count;
  if (static_cast<std::size_t>(count) != shards.size())
    throw std::invalid_argument("merge needs all " + std::to_string(count) + " shards, got " +
                                std::to_string(shards.size()));
  std::sort(shards.begin(), shards.end(), [](const ReachabilityMap& x, const ReachabilityMap& y) {
    return x.shard_index < y.shard_index;
  });
  const std::uint64_t definition = shardDefinitionHash(shards.front());
  for (int s = 0; s < count; ++s) {
    const ReachabilityMap& m = shards[static_cast<std::size_t>(s)];
    if (m.shard_index != s)
      throw std::invalid_argument("map shard " + std::to_string(s) + " of " +
                                  std::to_string(count) + " is missing or duplicated");
    if (shardDefinitionHash(m) != definition)
      throw std::invalid_argument("map shard " + std::to_string(s) +
                                  " was built from a different robot, chain or parameters");
  }
  // global part-A order: by sample index, whoever built it
  struct Sample {
    std::uint64_t ia;
    std::size_t shard, local;
  };
  std::vector<Sample> samples;
  for (std::size_t s = 0; s < shards.size(); ++s)
    for (std::size_t j = 0; j < shards[s].a_samples.size(); ++j)
      samples.push_back({shards[s].a_samples[j], s, j});
  std::sort(samples.begin(), samples.end(),
            [](const Sample& x, const Sample& y) { return x.ia < y.ia; });
  for (std::size_t i = 1; i < samples.size(); ++i)
    if (samples[i].ia == samples[i - 1].ia)
      throw std::invalid_argument("part-A sample " + std::to_string(samples[i].ia) +
                                  " is in two shards");
  ReachabilityMap map = shards.front();
  const std::size_t ns = map.swing_joint_names.size();
  map.shard_index = 0;
  map.shard_count = 1;
  map.a_samples.clear();
  map.a_swing.clear();
  map.entry_a.clear();
  map.entry_b.clear();
  map.entry_w.clear();
  map.entry_cell.clear();
  map.configs_sampled = map.configs_valid = map.a_sampled = 0;
  map.build_seconds = 0.0;
  std::vector<std::vector<std::uint32_t>> global(shards.size());
  for (std::size_t s = 0; s < shards.size(); ++s) global[s].resize(shards[s].a_samples.size());
  for (const Sample& x : samples) {
    global[x.shard][x.local] = static_cast<std::uint32_t>(map.a_samples.size());
    map.a_samples.push_back(x.ia);
    const auto& swing = shards[x.shard].a_swing;
    map.a_swing.insert(map.a_swing.end(), swing.begin() + static_cast<std::ptrdiff_t>(x.local * ns),
                       swing.begin() + static_cast<std::ptrdiff_t>((x.local + 1) * ns));
  }
  for (std::size_t s = 0; s < shards.size(); ++s) {
    const ReachabilityMap& m = shards[s];
    map.configs_sampled += m.configs_sampled;
    map.configs_valid += m.configs_valid;
    map.a_sampled += m.a_sampled;
    map.build_seconds = std::max(map.build_seconds, m.build_seconds);
    for (std::size_t e = 0; e < m.numEntries(); ++e) {
      map.entry_a.push_back(global[s][m.entry_a[e]]);
      map.entry_b.push_back(m.entry_b[e]);
      map.entry_w.push_back(m.entry_w[e]);
      map.entry_cell.push_back(m.entry_cell[e]);
    }
  }
  orderEntries(map);
  return map;
}

ReachabilityMap mergeSerializedShards(const std::vector<std::string>& parts,
                                      const ReachabilityMap& like) {
  std::vector<ReachabilityMap> shards;
  shards.reserve(parts.size());
  for (const std::string& bytes : parts) shards.push_back(deserializeShard(bytes, like));
  return mergeReachabilityShards(std::move(shards));
}

}  // namespace mobimo::reach
