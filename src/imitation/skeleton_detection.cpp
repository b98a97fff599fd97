// Body parts of a BVH skeleton by naming convention, else by the structure of the rest pose.
#include <mobimo/imitation/bvh_reader.hpp>
#include <mobimo/imitation/skeleton_detection.hpp>

#include <algorithm>
#include <cmath>
#include <optional>

namespace mobimo::imitation {

namespace {

constexpr int kNone = -1;

// The longest prefix every real joint shares, cut after its last ':', '_' or '-'.
std::string sharedPrefix(const RestSkeleton& s) {
  std::optional<std::string> common;
  std::size_t joints = 0;
  for (std::size_t j = 0; j < s.names.size(); ++j) {
    if (s.end_sites[j]) continue;
    ++joints;
    if (!common) {
      common = s.names[j];
      continue;
    }
    std::size_t n = 0;
    while (n < common->size() && n < s.names[j].size() && (*common)[n] == s.names[j][n]) ++n;
    common->resize(n);
  }
  if (!common || joints < 2) return {};
  const std::size_t cut = common->find_last_of(":_-");
  return cut == std::string::npos ? std::string() : common->substr(0, cut + 1);
}

std::optional<int> indexOf(const RestSkeleton& s, const std::string& name) {
  for (std::size_t j = 0; j < s.names.size(); ++j)
    if (s.names[j] == name) return static_cast<int>(j);
  return std::nullopt;
}

// Matches `m` with its names behind `prefix`; fills parts or the missing names.
bool matchConvention(const RestSkeleton& s, const BvhMapping& m, const std::string& prefix,
                     std::array<int, kBodyPartCount>& parts, std::vector<std::string>& missing) {
  missing.clear();
  for (const std::string& r : m.require)
    if (!indexOf(s, prefix + r)) missing.push_back(prefix + r);
  for (std::size_t p = 0; p < kBodyPartCount; ++p) {
    parts[p] = kNone;
    if (m.joints[p].empty()) continue;
    if (const std::optional<int> j = indexOf(s, prefix + m.joints[p]))
      parts[p] = *j;
    else
      missing.push_back(prefix + m.joints[p]);
  }
  return missing.empty();
}

// --- structure ---

struct Tree {
  const RestSkeleton& s;
  std::vector<std::vector<int>> children;
  explicit Tree(const RestSkeleton& skeleton) : s(skeleton), children(skeleton.names.size()) {
    for (std::size_t j = 0; j < s.parents.size(); ++j)
      if (s.parents[j] >= 0) children[static_cast<std::size_t>(s.parents[j])].push_back(int(j));
  }
  const Eigen::Vector3d& at(int j) const { return s.positions[static_cast<std::size_t>(j)]; }
  bool endSite(int j) const { return s.end_sites[static_cast<std::size_t>(j)]; }
  // root ... j
  std::vector<int> chain(int j) const {
    std::vector<int> c;
    for (int k = j; k >= 0; k = s.parents[static_cast<std::size_t>(k)]) c.push_back(k);
    std::reverse(c.begin(), c.end());
    return c;
  }
  bool descends(int j, int ancestor) const {
    for (int k = j; k >= 0; k = s.parents[static_cast<std::size_t>(k)])
      if (k == ancestor) return true;
    return false;
  }
  int deepestCommonAncestor(const std::vector<int>& joints) const {
    std::vector<int> common = chain(joints.front());
    for (const int j : joints) {
      const std::vector<int> c = chain(j);
      std::size_t n = 0;
      while (n < common.size() && n < c.size() && common[n] == c[n]) ++n;
      common.resize(n);
    }
    return common.empty() ? kNone : common.back();
  }
};

struct Failure {
  std::string reason;
};

}  // namespace

std::string SkeletonDetection::refusal() const {
  std::string text = "no known skeleton: tried";
  for (std::size_t i = 0; i < tried.size(); ++i) {
    text += (i == 0 ? " " : "; ") + tried[i].convention + " (missing";
    for (std::size_t k = 0; k < tried[i].missing.size(); ++k)
      text += (k == 0 ? " " : ", ") + tried[i].missing[k];
    text += ")";
  }
  text += "; by structure: " + (structure_failure.empty() ? "not tried" : structure_failure);
  text += " (give a mapping file with --mapping)";
  return text;
}

SkeletonDetection detectSkeletonByStructure(const RestSkeleton& s) {
  SkeletonDetection out;
  out.body_parts.fill(kNone);
  const Tree tree(s);
  const std::size_t n = s.names.size();
  const auto fail = [&](const std::string& reason) {
    out.structure_failure = reason;
    out.body_parts.fill(kNone);
    return out;
  };
  if (n < 6 || s.parents.size() != n || s.positions.size() != n || s.end_sites.size() != n)
    return fail("fewer than 6 joints");
  double floor_z = s.positions[0].z(), top_z = floor_z;
  for (const Eigen::Vector3d& p : s.positions) {
    floor_z = std::min(floor_z, p.z());
    top_z = std::max(top_z, p.z());
  }
  const double h = top_z - floor_z;
  if (!(h > 0.0)) return fail("the rest skeleton has no height");
  std::vector<int> leaves;
  for (std::size_t j = 0; j < n; ++j)
    if (tree.children[j].empty()) leaves.push_back(static_cast<int>(j));
  const Eigen::Vector3d& root = tree.at(0);

  // feet: the lowest end below the root on each side
  std::array<int, 2> foot_leaf{kNone, kNone};  // by sign of y: [0] y > 0, [1] y < 0
  for (const int leaf : leaves) {
    const Eigen::Vector3d& p = tree.at(leaf);
    if (p.z() > root.z() - 0.25 * h || std::abs(p.y() - root.y()) < 1e-9) continue;
    const std::size_t side = p.y() > root.y() ? 0 : 1;
    if (foot_leaf[side] == kNone || p.z() < tree.at(foot_leaf[side]).z()) foot_leaf[side] = leaf;
  }
  if (foot_leaf[0] == kNone || foot_leaf[1] == kNone)
    return fail("no leg chain ends below the root on both sides");
  const int pelvis = tree.deepestCommonAncestor({foot_leaf[0], foot_leaf[1]});
  std::array<int, 2> hip{kNone, kNone}, ankle{kNone, kNone};
  for (std::size_t side = 0; side < 2; ++side) {
    const std::vector<int> c = tree.chain(foot_leaf[side]);
    const auto from = std::find(c.begin(), c.end(), pelvis) + 1;
    for (auto it = from; it != c.end() && hip[side] == kNone; ++it)
      if (std::abs(tree.at(*it).y() - tree.at(pelvis).y()) > 0.025 * h) hip[side] = *it;
    for (auto it = from; it != c.end() && ankle[side] == kNone; ++it)
      if (!tree.endSite(*it) && tree.at(*it).z() < floor_z + 0.12 * h && *it != hip[side])
        ankle[side] = *it;
    if (hip[side] == kNone || ankle[side] == kNone || !tree.descends(ankle[side], hip[side]))
      return fail(std::string("the ") + (side == 0 ? "+Y" : "-Y") +
                  " leg chain has no hip aside of the pelvis above an ankle near the floor");
  }
  // facing: toes (the foot ends) ahead of the ankles along +X, else the character faces -X
  double forward = 0.0;
  for (std::size_t side = 0; side < 2; ++side)
    forward += tree.at(foot_leaf[side]).x() - tree.at(ankle[side]).x();
  const bool faces_back = forward < -0.01 * h;

  // arms: ends aside of the pelvis, not in a leg, below the top of the head
  int highest = leaves.front();
  for (const int leaf : leaves)
    if (tree.at(leaf).z() > tree.at(highest).z()) highest = leaf;
  std::array<std::vector<int>, 2> arm_leaves;
  for (const int leaf : leaves) {
    if (leaf == highest || tree.descends(leaf, hip[0]) || tree.descends(leaf, hip[1])) continue;
    const Eigen::Vector3d& p = tree.at(leaf);
    const double lateral = p.y() - tree.at(pelvis).y();
    if (std::abs(lateral) < 0.08 * h || p.z() > top_z - 0.08 * h || p.z() < root.z() - 0.25 * h)
      continue;
    arm_leaves[lateral > 0 ? 0 : 1].push_back(leaf);
  }
  if (arm_leaves[0].empty() || arm_leaves[1].empty())
    return fail("no arm chain ends aside of the trunk on both sides");
  std::array<int, 2> wrist{kNone, kNone}, shoulder{kNone, kNone};
  for (std::size_t side = 0; side < 2; ++side) {
    const std::vector<int>& ends = arm_leaves[side];
    int w = ends.size() > 1 ? tree.deepestCommonAncestor(ends) : ends.front();
    if (ends.size() == 1 && tree.endSite(w)) w = s.parents[static_cast<std::size_t>(w)];
    wrist[side] = w;
  }
  const int chest = tree.deepestCommonAncestor({wrist[0], wrist[1]});
  if (chest == kNone || chest == wrist[0] || chest == wrist[1])
    return fail("the two arm chains share no trunk joint");
  for (std::size_t side = 0; side < 2; ++side) {
    const std::vector<int> c = tree.chain(wrist[side]);
    const auto from = std::find(c.begin(), c.end(), chest) + 1;
    for (auto it = from; it != c.end() && shoulder[side] == kNone; ++it)
      if (std::abs(tree.at(*it).y() - tree.at(chest).y()) > 0.06 * h) shoulder[side] = *it;
    if (shoulder[side] == kNone || shoulder[side] == wrist[side])
      return fail(std::string("the ") + (side == 0 ? "+Y" : "-Y") +
                  " arm chain has no shoulder between the trunk and the hand");
  }
  // head: the deepest joint of the chain to the highest end below 95% of the height (the skull's
  // base; a joint at the top of the head, Mixamo's HeadTop_End, is above it)
  int head = kNone;
  for (const int j : tree.chain(highest))
    if (!tree.endSite(j) && tree.descends(j, chest) && j != chest &&
        tree.at(j).z() <= floor_z + 0.95 * h)
      head = j;
  const std::size_t left = faces_back ? 1 : 0, right = 1 - left;
  const auto set = [&](BodyPart part, int joint) {
    out.body_parts[static_cast<std::size_t>(part)] = joint;
  };
  set(BodyPart::Pelvis, pelvis);
  set(BodyPart::Head, head);
  set(BodyPart::LeftShoulder, shoulder[left]);
  set(BodyPart::RightShoulder, shoulder[right]);
  set(BodyPart::LeftHand, wrist[left]);
  set(BodyPart::RightHand, wrist[right]);
  set(BodyPart::LeftHip, hip[left]);
  set(BodyPart::RightHip, hip[right]);
  set(BodyPart::LeftFoot, ankle[left]);
  set(BodyPart::RightFoot, ankle[right]);
  out.convention = "structure";
  return out;
}

SkeletonDetection detectSkeleton(const RestSkeleton& skeleton,
                                 const std::vector<BvhMapping>& conventions) {
  SkeletonDetection out;
  out.body_parts.fill(kNone);
  const std::string prefix = sharedPrefix(skeleton);
  std::vector<std::string> missing;
  for (const BvhMapping& m : conventions) {
    std::vector<std::string> prefixes;
    if (!m.name_space.empty()) {
      if (prefix.starts_with(m.name_space)) prefixes.push_back(prefix);
    } else {
      prefixes.emplace_back();
      if (!prefix.empty()) prefixes.push_back(prefix);
    }
    std::vector<std::string> first_missing;
    for (const std::string& p : prefixes) {
      if (matchConvention(skeleton, m, p, out.body_parts, missing)) {
        out.convention = m.name;
        out.stripped_prefix = p;
        return out;
      }
      if (first_missing.empty() || missing.size() < first_missing.size()) first_missing = missing;
    }
    if (prefixes.empty()) first_missing.push_back("a joint prefix '" + m.name_space + "...:'");
    out.tried.push_back({m.name, std::move(first_missing)});
  }
  SkeletonDetection by_structure = detectSkeletonByStructure(skeleton);
  by_structure.tried = std::move(out.tried);
  return by_structure;
}

}  // namespace mobimo::imitation
