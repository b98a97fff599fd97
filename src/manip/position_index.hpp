#pragma once
// Private: a static k-d tree (nanoflann) over 3-D positions, for PTRM edges and queries.
#include <Eigen/Core>
#include <nanoflann.hpp>

#include <memory>
#include <utility>
#include <vector>

namespace mobimo::manip::detail {

class PositionIndex {
 public:
  explicit PositionIndex(const std::vector<Eigen::Vector3d>& points)
      : cloud_(std::make_unique<Cloud>(Cloud{&points})),
        index_(std::make_unique<Tree>(3, *cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(10))) {
    index_->buildIndex();
  }
  /// Indices and squared distances of the points within `radius` [m] of p, nearest first.
  void radius(const Eigen::Vector3d& p, double radius,
              std::vector<std::pair<std::uint32_t, double>>& out) const {
    out.clear();
    nanoflann::SearchParams params;
    params.sorted = true;
    index_->radiusSearch(p.data(), radius * radius, out, params);
  }
  /// Up to k nearest points of p: indices and squared distances, nearest first.
  std::size_t nearest(const Eigen::Vector3d& p, std::size_t k, std::uint32_t* indices,
                      double* squared) const {
    return index_->knnSearch(p.data(), k, indices, squared);
  }

 private:
  struct Cloud {
    const std::vector<Eigen::Vector3d>* points;
    std::size_t kdtree_get_point_count() const { return points->size(); }
    double kdtree_get_pt(std::size_t i, std::size_t d) const {
      return (*points)[i][static_cast<Eigen::Index>(d)];
    }
    template <class Box>
    bool kdtree_get_bbox(Box&) const {
      return false;
    }
  };
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>,
                                                   Cloud, 3, std::uint32_t>;
  std::unique_ptr<Cloud> cloud_;  // heap: the tree keeps a reference, the index may move
  std::unique_ptr<Tree> index_;
};

}  // namespace mobimo::manip::detail
