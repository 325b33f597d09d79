#pragma once
// Fixed-capacity ring buffer (paper section 2.1: a circular buffer of recent registered points
// gives sparse sensors more context). Storage is allocated once; pushing past the capacity
// overwrites the oldest element, so the steady state never allocates.

#include <cstddef>
#include <stdexcept>
#include <vector>

namespace drl {

template <class T>
class RingBuffer {
 public:
  explicit RingBuffer(std::size_t capacity) : data_(capacity) {
    if (capacity == 0) throw std::invalid_argument("RingBuffer capacity must be positive");
  }

  std::size_t capacity() const { return data_.size(); }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  bool full() const { return size_ == data_.size(); }
  void clear() { size_ = head_ = 0; }

  void push(const T& value) {
    data_[head_] = value;
    head_ = (head_ + 1) % data_.size();
    if (size_ < data_.size()) ++size_;
  }

  /// Element i, 0 being the oldest.
  const T& operator[](std::size_t i) const {
    const std::size_t start = (head_ + data_.size() - size_) % data_.size();
    return data_[(start + i) % data_.size()];
  }

  template <class F>
  void forEach(F&& f) const {
    for (std::size_t i = 0; i < size_; ++i) f((*this)[i]);
  }

 private:
  std::vector<T> data_;
  std::size_t head_ = 0;  // where the next element goes
  std::size_t size_ = 0;
};

}  // namespace drl
