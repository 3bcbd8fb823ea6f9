# Tests use no framework: test/support/check.hpp and CTest. Each test/<dir>/test_*.cpp is one
# executable registered with the label of its directory (unit, replay, sim, fault).
add_library(naowalk_check INTERFACE)
target_include_directories(naowalk_check INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)

# CTest's TIMEOUT is a bound for a hung test only, never a performance check (those live in naowalk-bench):
# the slowest test takes ~11 s in Release here, sanitizer code runs ~15x slower, and a slow machine under full
# load (tools/run-tests-under-load.sh) several times more again.
if(NAOWALK_SANITIZE)
  set(naowalk_test_timeout 3000)
else()
  set(naowalk_test_timeout 600)
endif()

# naowalk_test_dir(<dir> <label> <libraries...>)
function(naowalk_test_dir dir label)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/test_*.cpp)
  foreach(src ${sources})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE naowalk_check naowalk_support ${ARGN})
    naowalk_warnings(${name})
    add_test(NAME ${name} COMMAND ${name})
    set_tests_properties(${name} PROPERTIES LABELS ${label} TIMEOUT ${naowalk_test_timeout}
      WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  endforeach()
endfunction()

naowalk_test_dir(unit unit naowalk::naowalk)
if(TARGET naowalk::module)
  naowalk_test_dir(module unit naowalk::module)
  naowalk_test_dir(replay replay naowalk::module)
endif()
if(TARGET naowalk_sim)
  naowalk_test_dir(sim sim naowalk_sim)
  naowalk_test_dir(fault fault naowalk_sim)
endif()
# Rendering (issue 16): label sim. Without EGL headers the tests are built anyway and report SKIPPED (77).
if(TARGET naowalk_render)
  naowalk_test_dir(render sim naowalk_render)
  get_property(naowalk_can_render GLOBAL PROPERTY NAOWALK_SIM_CAN_RENDER)
  foreach(name test_render_frames test_render_determinism)
    set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77)
    if(naowalk_can_render)
      target_compile_definitions(${name} PRIVATE NAOWALK_SIM_HAVE_EGL=1)
    endif()
    # Not in the ASan+UBSan suite: the frames come from Mesa's llvmpipe (uninstrumented, JIT-compiled shaders,
    # driver allocations kept until exit that LeakSanitizer can report as leaks) — a run there would test Mesa, not
    # us. The Release suite runs them; the renderer's own code is small and bounds-checked by the frame tests.
    if(NAOWALK_SANITIZE)
      set_tests_properties(${name} PROPERTIES DISABLED TRUE)
    endif()
  endforeach()
endif()
# Joint identification (issue 12): naowalk-sim's PT2 fits of the calibrated leg joints (air, Stiffness 0.8)
# agree with an independent fit of the same trace (tools/sim/independent-pt2-fit.py: Python, pattern search).
# Release only: the check is of the fit, not of memory safety, and Python's fit takes ~20 s on its own.
if(TARGET naowalk-sim AND NOT NAOWALK_SANITIZE)
  add_test(NAME sim_joint_response_independent_fit
    COMMAND bash -c "command -v python3 >/dev/null || exit 77; \"$1\" --scenario joint-response --conditions air --stiffnesses 0.8 --no-figures --out \"$2\" && python3 \"$3\" \"$2\""
      _ $<TARGET_FILE:naowalk-sim> ${CMAKE_CURRENT_BINARY_DIR}/joint-response ${PROJECT_SOURCE_DIR}/tools/sim/independent-pt2-fit.py)
  set_tests_properties(sim_joint_response_independent_fit PROPERTIES LABELS sim SKIP_RETURN_CODE 77
    TIMEOUT ${naowalk_test_timeout})
endif()
# Sweeps across machines through naowalk-sim itself (test/sim/sweep-shards.sh): 3 shards + merge == the
# unsharded run, byte for byte, for push-sweep, tilt-release and model-sensitivity on small grids; refusals.
if(TARGET naowalk-sim)
  add_test(NAME sim_sweep_shards
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sim/sweep-shards.sh $<TARGET_FILE:naowalk-sim>
      ${CMAKE_CURRENT_BINARY_DIR}/sweep-shards)
  set_tests_properties(sim_sweep_shards PROPERTIES LABELS sim TIMEOUT ${naowalk_test_timeout}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
endif()

# The README's usage example, extracted from README.md at configure time, so it cannot drift.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/README.md)
file(READ ${PROJECT_SOURCE_DIR}/README.md readme)
string(REGEX MATCH "<!-- example:begin -->[^`]*```cpp\n(.*)```[^`]*<!-- example:end -->" _ "${readme}")
if(NOT CMAKE_MATCH_1)
  message(FATAL_ERROR "README.md has no ```cpp block between <!-- example:begin --> and <!-- example:end -->")
endif()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/readme_example.cpp "${CMAKE_MATCH_1}")
add_executable(readme_example ${CMAKE_CURRENT_BINARY_DIR}/readme_example.cpp)
target_link_libraries(readme_example PRIVATE naowalk::naowalk)
naowalk_warnings(readme_example)
add_test(NAME readme_example COMMAND readme_example)
set_tests_properties(readme_example PROPERTIES LABELS unit)

# A consumer project built against an install tree: proves find_package(naowalk CONFIG) works.
set(install_prefix ${CMAKE_CURRENT_BINARY_DIR}/install-tree)
add_test(NAME install_tree
  COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${install_prefix})
set_tests_properties(install_tree PROPERTIES LABELS unit FIXTURES_SETUP installed)
add_test(NAME install_consumer
  COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test
    ${CMAKE_CURRENT_SOURCE_DIR}/consumer ${CMAKE_CURRENT_BINARY_DIR}/consumer-build
    --build-generator ${CMAKE_GENERATOR}
    --build-options -DCMAKE_PREFIX_PATH=${install_prefix} -DCMAKE_BUILD_TYPE=Release
    --test-command consumer)
set_tests_properties(install_consumer PROPERTIES LABELS unit FIXTURES_REQUIRED installed)

# The repository stands alone: no tracked file names a path of a build or developer machine or a folder
# beside the repository (test/repo/check-machine-paths.sh); the selftest plants such paths in a scratch
# tree and checks each is reported with its file:line and nothing legitimate is.
add_test(NAME repo_no_machine_paths
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/repo/check-machine-paths.sh ${PROJECT_SOURCE_DIR})
add_test(NAME repo_no_machine_paths_selftest
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/repo/check-machine-paths-selftest.sh
    ${CMAKE_CURRENT_BINARY_DIR}/machine-paths-selftest)
set_tests_properties(repo_no_machine_paths repo_no_machine_paths_selftest PROPERTIES LABELS unit)

# The default build runs on a NAO V6 (Atom E3845: x86-64-v2, no AVX): the compile flags ask for nothing
# more and the libraries and naowalk-module contain no AVX/BMI instruction (test/repo/check-isa.sh). The
# selftest compiles a loop with -mavx2 -mfma and expects the check to fail on it.
string(TOUPPER "${CMAKE_BUILD_TYPE}" naowalk_build_type)
get_directory_property(naowalk_dir_options DIRECTORY ${PROJECT_SOURCE_DIR} COMPILE_OPTIONS)
# Generator expressions (the sanitizer build's compiler-specific warning switch) cannot be evaluated in a test
# command, and choose no instruction set: leave them out of the flags checked.
list(FILTER naowalk_dir_options EXCLUDE REGEX "^\\$<")
list(JOIN naowalk_dir_options " " naowalk_dir_options)
set(naowalk_isa_files $<TARGET_FILE:naowalk>)
if(TARGET naowalk_module)
  list(APPEND naowalk_isa_files $<TARGET_FILE:naowalk_module>)
endif()
if(TARGET naowalk-module)
  list(APPEND naowalk_isa_files $<TARGET_FILE:naowalk-module>)
endif()
add_test(NAME build_isa_x86_64_v2
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/repo/check-isa.sh
    "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${naowalk_build_type}} ${naowalk_dir_options}" ${naowalk_isa_files})
add_test(NAME build_isa_x86_64_v2_selftest
  COMMAND bash -c "printf 'void f(double* a, const double* b) { for (int i = 0; i < 64; ++i) a[i] += a[i] * b[i]; }\\n' > isa_selftest.cpp && \"$0\" -O3 -mavx2 -mfma -c isa_selftest.cpp -o isa_selftest.o && bash \"$1\" '' isa_selftest.o"
    ${CMAKE_CXX_COMPILER} ${CMAKE_CURRENT_SOURCE_DIR}/repo/check-isa.sh
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(build_isa_x86_64_v2 build_isa_x86_64_v2_selftest PROPERTIES LABELS unit SKIP_RETURN_CODE 77)
# Passes only on the check's failure message (a compile error of the snippet does not count).
set_tests_properties(build_isa_x86_64_v2_selftest PROPERTIES
  PASS_REGULAR_EXPRESSION "isa_selftest.o uses instructions beyond x86-64-v2")
