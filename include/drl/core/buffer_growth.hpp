#pragma once
// Reserving room in a buffer that is reused update after update. A plain reserve(n) with the
// exact size reallocates every time an input is a little larger than any before (a laser with
// one more valid beam), so a long run keeps allocating; growing at least geometrically bounds
// the reallocations of a whole run by the logarithm of its largest input.

#include <algorithm>
#include <cstddef>
#include <vector>

namespace drl {

/// Ensures `buffer` can hold `n` elements without reallocating, growing to at least twice its
/// capacity when it must grow.
template <class T, class Allocator>
void reserveGrowing(std::vector<T, Allocator>& buffer, std::size_t n) {
  if (n > buffer.capacity()) buffer.reserve(std::max(n, 2 * buffer.capacity()));
}

}  // namespace drl
