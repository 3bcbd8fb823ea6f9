# A minimal downstream project: it only knows the installed naowalk package.
cmake_minimum_required(VERSION 3.25)
project(naowalk_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(naowalk CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE naowalk::naowalk)
