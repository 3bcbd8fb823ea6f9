cmake_minimum_required(VERSION 3.25)
project(naowalk VERSION 0.1.0
  DESCRIPTION "Lateral disturbance rejection walking engine for the Nao humanoid"
  LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(NAOWALK_BUILD_TESTS "Build the tests" ON)
option(NAOWALK_BUILD_TOOLS "Build naowalk-pattern, naowalk-bench and the other tools" ON)
option(NAOWALK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(NAOWALK_FUZZ "Build the libFuzzer harnesses in test/fuzz (clang only; tools/fuzz.sh)" OFF)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(NaowalkWarnings)

if(NAOWALK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  # GCC's -Wmaybe-uninitialized gives false positives under -fsanitize=address (different inlining), e.g. in
  # boost::property_tree's stream_translator; with -Werror they would break the sanitizer build.
  add_compile_options($<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  add_link_options(-fsanitize=address,undefined)
  # Line tables only (-g1), compressed (-gz): a report still names file:line, inlined frames included, and the
  # ~60 test executables, each linking the simulator statically, stay small. With full -g the build took
  # 4.2 GB, ~100 MB per executable, and filled a CI machine's disk.
  add_compile_options(-g1 -gz)
  add_link_options(-gz)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_subdirectory(src)
if(NAOWALK_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(NAOWALK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()
if(NAOWALK_FUZZ)
  add_subdirectory(test/fuzz)
endif()

# ---- install: headers, library and a CMake package (find_package(naowalk CONFIG)) ----
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS naowalk EXPORT naowalkTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/naowalk DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  PATTERN "module" EXCLUDE)
install(EXPORT naowalkTargets NAMESPACE naowalk:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/naowalk)
configure_package_config_file(cmake/naowalkConfig.cmake.in
  ${PROJECT_BINARY_DIR}/naowalkConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/naowalk)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/naowalkConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/naowalkConfig.cmake ${PROJECT_BINARY_DIR}/naowalkConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/naowalk)
