# A project that uses the *installed* drl package, as a user would.
cmake_minimum_required(VERSION 3.20)
project(drl_consumer LANGUAGES CXX)
find_package(drl 0.1 REQUIRED COMPONENTS io pcl octomap)
add_executable(consumer_app main.cpp)
target_link_libraries(consumer_app PRIVATE drl::drl drl::io drl::pcl drl::octomap)
