# naowalk-sim: the simulated Nao serving the LoLA device socket (scenarios, metrics, trace, figures).
# Needs the simulator (MuJoCo) and the module library; skipped without them.
if(TARGET naowalk_sim AND TARGET naowalk::module)
  find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
  add_executable(naowalk-sim main.cpp)
  target_link_libraries(naowalk-sim PRIVATE naowalk_sim naowalk_render naowalk::module Boost::program_options)
  # The gnuplot scripts next to this file (override at run time with $NAOWALK_SIM_GNUPLOT_DIR).
  target_compile_definitions(naowalk-sim PRIVATE NAOWALK_SIM_GNUPLOT_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  # The model-sensitivity variants (override at run time with --variants FILE).
  target_compile_definitions(naowalk-sim PRIVATE
    NAOWALK_SIM_VARIANTS_PATH="${PROJECT_SOURCE_DIR}/tools/experiments/model-variants.ini")
  naowalk_warnings(naowalk-sim)
  install(TARGETS naowalk-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
