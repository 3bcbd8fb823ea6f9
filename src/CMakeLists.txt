# The core library: Eigen only. Every src/*.cpp belongs to it.
file(GLOB NAOWALK_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(naowalk ${NAOWALK_CORE_SOURCES})
add_library(naowalk::naowalk ALIAS naowalk)
target_include_directories(naowalk PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(naowalk PUBLIC Eigen3::Eigen)
naowalk_warnings(naowalk)

# Internal helpers for tests and benchmarks (not installed).
add_library(naowalk_support INTERFACE)
target_include_directories(naowalk_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/module/CMakeLists.txt)
  add_subdirectory(module)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sim/CMakeLists.txt)
  add_subdirectory(sim)
endif()
