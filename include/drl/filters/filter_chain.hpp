#pragma once
// A preprocessing chain composed at compile time: FilterChain<Vec, RangeFilter, VoxelGrid<2>,
// RandomSample> applies each filter in order (paper section 2.2: separate chains for the map
// and for the sensor cloud). Two internal buffers are reused, so a warm chain does not allocate.
// Every filter provides `void filter(const std::vector<Vec>& in, std::vector<Vec>& out)`.

#include <tuple>
#include <utility>
#include <vector>

namespace drl {

template <class Vec, class... Filters>
class FilterChain {
 public:
  std::tuple<Filters...> filters;

  FilterChain() = default;
  explicit FilterChain(Filters... f) : filters(std::move(f)...) {}

  template <std::size_t I>
  auto& get() {
    return std::get<I>(filters);
  }

  void apply(const std::vector<Vec>& in, std::vector<Vec>& out) {
    if constexpr (sizeof...(Filters) == 0) {
      out.assign(in.begin(), in.end());
    } else {
      applyFrom<0>(in, out);
    }
  }

 private:
  template <std::size_t I>
  void applyFrom(const std::vector<Vec>& in, std::vector<Vec>& out) {
    constexpr std::size_t N = sizeof...(Filters);
    if constexpr (I + 1 == N) {
      std::get<I>(filters).filter(in, out);
    } else {
      std::vector<Vec>& tmp = (I % 2 == 0) ? a_ : b_;
      std::get<I>(filters).filter(in, tmp);
      applyFrom<I + 1>(tmp, out);
    }
  }
  std::vector<Vec> a_, b_;
};

}  // namespace drl
