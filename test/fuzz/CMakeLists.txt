# libFuzzer harnesses (NAOWALK_FUZZ=ON, clang only). tools/fuzz.sh configures a separate build with this
# on and runs every harness; see test/fuzz/README.md.
#
# Coverage feedback needs the code under test instrumented, so this directory adds
# -fsanitize=fuzzer-no-link,address,undefined to the naowalk and naowalk_module libraries of this build
# (and the ASan/UBSan runtime to everything that links them). A NAOWALK_FUZZ build is therefore a fuzzing
# build only; tools/fuzz.sh turns the tests and tools off in it.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "NAOWALK_FUZZ=ON needs clang and libFuzzer (tools/install-deps.sh --dev): "
                      "configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
if(NOT TARGET naowalk_module)
  message(FATAL_ERROR "NAOWALK_FUZZ=ON needs the module library (src/module, Boost)")
endif()

# -fno-sanitize-recover: a UBSan finding must abort, or libFuzzer never sees it.
set(naowalk_fuzz_sanitizers -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
foreach(lib naowalk naowalk_module)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link ${naowalk_fuzz_sanitizers})
  target_link_options(${lib} INTERFACE -fsanitize=address,undefined)
endforeach()

set(NAOWALK_FUZZ_HARNESSES fuzz_lola fuzz_control_line fuzz_config)
foreach(h ${NAOWALK_FUZZ_HARNESSES})
  add_executable(${h} ${CMAKE_CURRENT_SOURCE_DIR}/${h}.cpp)
  target_link_libraries(${h} PRIVATE naowalk::module)
  target_include_directories(${h} PRIVATE ${PROJECT_SOURCE_DIR}/test/support)
  target_compile_options(${h} PRIVATE -fsanitize=fuzzer ${naowalk_fuzz_sanitizers})
  target_link_options(${h} PRIVATE -fsanitize=fuzzer,address,undefined)
  naowalk_warnings(${h})
endforeach()
add_custom_target(naowalk_fuzz DEPENDS ${NAOWALK_FUZZ_HARNESSES})

# The seed generator (not a harness): fuzz_make_seeds <dir> rewrites the generated seeds.
add_executable(fuzz_make_seeds ${CMAKE_CURRENT_SOURCE_DIR}/make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE naowalk::module)
target_include_directories(fuzz_make_seeds PRIVATE ${PROJECT_SOURCE_DIR}/test/support)
naowalk_warnings(fuzz_make_seeds)

# With tests enabled, replay the committed corpus once per harness (-runs=0: every seed and regression
# input executed, no mutation) so a regression input that crashes again fails ctest.
if(NAOWALK_BUILD_TESTS)
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
  add_test(NAME fuzz_lola_corpus COMMAND fuzz_lola -runs=0 ${corpus}/lola)
  add_test(NAME fuzz_control_line_corpus COMMAND fuzz_control_line -runs=0 ${corpus}/control_line)
  add_test(NAME fuzz_config_corpus COMMAND fuzz_config -runs=0 ${corpus}/config)
  set_tests_properties(fuzz_lola_corpus fuzz_control_line_corpus fuzz_config_corpus PROPERTIES LABELS fuzz)
endif()
