add_executable(naowalk-bench main.cpp)
target_link_libraries(naowalk-bench PRIVATE naowalk::naowalk naowalk_support)
string(TOUPPER "${CMAKE_BUILD_TYPE}" build_type_upper)
target_compile_definitions(naowalk-bench PRIVATE
  NAOWALK_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
  NAOWALK_CXX_FLAGS="${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${build_type_upper}}")
naowalk_warnings(naowalk-bench)
install(TARGETS naowalk-bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
