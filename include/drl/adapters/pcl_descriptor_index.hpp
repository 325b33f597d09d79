#pragma once
// Descriptor matching: pcl::KdTreeFLANN over the descriptors of a FeatureSet
// (drl/adapters/pcl_descriptors.hpp).

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_representation.h>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "drl/adapters/pcl_descriptors.hpp"
#include "drl/adapters/pcl_feature_types.hpp"
#include "drl/core/error.hpp"

namespace drl {

/// pcl::KdTreeFLANN over the descriptors of a FeatureSet (exact single kd-tree, as PCL's
/// registration uses). The representation copies only the descriptor values, never the local
/// reference frame some signatures carry.
template <FeatureDescriptor D>
class DescriptorIndex {
 public:
  using Signature = typename D::Signature;

  void build(const FeatureSet& set) {
    if (set.dimension != D::kDimension) {
      throw Error("descriptor index: the feature set holds '" + set.descriptor +
                  "' descriptors, not '" + std::string(D::kName) + "'");
    }
    cloud_.reset(new pcl::PointCloud<Signature>);
    cloud_->resize(set.size());
    for (std::size_t i = 0; i < set.size(); ++i) {
      std::copy_n(set.descriptor_data(i), D::kDimension, D::values((*cloud_)[i]));
    }
    tree_.reset(new pcl::KdTreeFLANN<Signature>(true));
    tree_->setPointRepresentation(typename Representation::ConstPtr(new Representation));
    if (!cloud_->empty()) tree_->setInputCloud(cloud_);
  }

  std::size_t size() const { return cloud_ ? cloud_->size() : 0; }

  /// The k nearest descriptors of `query` (D::kDimension floats), nearest first.
  int nearest(const float* query, int k, pcl::Indices& indices,
              std::vector<float>& squared_distances) const {
    indices.clear();
    squared_distances.clear();
    if (size() == 0 || k <= 0) return 0;
    Signature q{};
    std::copy_n(query, D::kDimension, D::values(q));
    return tree_->nearestKSearch(q, std::min<int>(k, static_cast<int>(size())), indices,
                                 squared_distances);
  }

 private:
  class Representation : public pcl::PointRepresentation<Signature> {
   public:
    using ConstPtr = typename pcl::PointRepresentation<Signature>::ConstPtr;
    Representation() { this->nr_dimensions_ = D::kDimension; }
    void copyToFloatArray(const Signature& p, float* out) const override {
      std::copy_n(D::values(p), D::kDimension, out);
    }
  };

  typename pcl::PointCloud<Signature>::Ptr cloud_;
  std::shared_ptr<pcl::KdTreeFLANN<Signature>> tree_;
};
}  // namespace drl
