# naowalk-replay: serves a recorded cycle log to naowalk-module and checks its answers; records golden logs.
if(TARGET naowalk::module)
  find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
  add_executable(naowalk-replay main.cpp)
  target_link_libraries(naowalk-replay PRIVATE naowalk::module Boost::program_options)
  naowalk_warnings(naowalk-replay)
  install(TARGETS naowalk-replay RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
