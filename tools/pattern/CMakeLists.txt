add_executable(naowalk-pattern main.cpp)
target_link_libraries(naowalk-pattern PRIVATE naowalk::naowalk)
naowalk_warnings(naowalk-pattern)
install(TARGETS naowalk-pattern RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
