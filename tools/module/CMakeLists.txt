# naowalk-module: the robot-side locomotion process (LoLA device socket, control endpoint, cycle log).
if(TARGET naowalk::module)
  find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
  add_executable(naowalk-module main.cpp)
  target_link_libraries(naowalk-module PRIVATE naowalk::module naowalk_support Boost::program_options)
  naowalk_warnings(naowalk-module)
  install(TARGETS naowalk-module RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
