find_package(Boost 1.74 REQUIRED)   # header-only Asio; another developer adds the module sources here too
find_package(Threads REQUIRED)
file(GLOB NAOWALK_MODULE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(naowalk_module ${NAOWALK_MODULE_SOURCES})
add_library(naowalk::module ALIAS naowalk_module)
target_link_libraries(naowalk_module PUBLIC naowalk::naowalk Boost::boost Threads::Threads)
naowalk_warnings(naowalk_module)
