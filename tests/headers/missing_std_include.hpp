#pragma once
// Planted for the drl_header_includes_catches_missing test: uses std::move without <utility>,
// which cpplint must report (the test passes when cpplint fails on this file).
#include <vector>

inline std::vector<int> takeAll(std::vector<int>& v) { return std::move(v); }
