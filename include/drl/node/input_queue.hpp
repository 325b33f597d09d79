#pragma once
// The bounded queue a node core keeps its inputs in while they wait for their transforms
// (drl/node/planar_node_core.hpp: scans; spatial_node_core.hpp: clouds). A ring of reused
// slots: pushing copies into a slot whose buffers have already grown, so a node in steady
// state does not allocate per input.

#include <cstddef>
#include <vector>

#include "drl/core/error.hpp"

namespace drl {

template <class T>
class InputQueue {
 public:
  explicit InputQueue(std::size_t capacity) : slots_(capacity) {
    if (capacity == 0) throw Error("node: the input queue needs room for one input");
  }

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  bool full() const { return size_ == slots_.size(); }

  /// The oldest input.
  T& front() { return slots_[head_]; }
  /// The slot after the newest, now part of the queue; the caller fills it (the queue must
  /// not be full: pop, counting the drop, first).
  T& push() {
    if (full()) throw Error("node: push onto a full input queue");
    T& slot = slots_[(head_ + size_) % slots_.size()];
    ++size_;
    return slot;
  }
  void pop() {
    head_ = (head_ + 1) % slots_.size();
    --size_;
  }

 private:
  std::vector<T> slots_;
  std::size_t head_ = 0, size_ = 0;
};

}  // namespace drl
