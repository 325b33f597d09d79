// Precompiled for drl_tests_core: what nearly every test parses (Catch2's single header,
// Eigen, the standard library). drl's own headers stay out, so a change to one of them does
// not rebuild the precompiled header.
#include <Eigen/Core>
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>
