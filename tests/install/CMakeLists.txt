# A program of its own, outside the project's tree, that uses the installed libraries.
cmake_minimum_required(VERSION 3.25)
project(shaketable_consumer LANGUAGES CXX)
find_package(shaketable 0.1 REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE shaketable::servo shaketable::protocol)
