# naowalk_sim: the simulated Nao (MuJoCo 2.2). Optional: without MuJoCo the target is not defined and
# the `sim` tests are skipped. Debian's mujocoConfig.cmake is broken (it needs libqhull-dev and GL),
# so MuJoCo is located directly and wrapped in an imported target.
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
find_library(MUJOCO_LIBRARY mujoco)
find_package(Boost 1.70 QUIET)  # header-only Boost.PropertyTree for the parameter file

if(NOT MUJOCO_INCLUDE_DIR OR NOT MUJOCO_LIBRARY)
  message(STATUS "naowalk: MuJoCo not found (mujoco/mujoco.h, libmujoco) - naowalk_sim and the sim tests are skipped")
  return()
endif()
if(NOT Boost_FOUND)
  message(STATUS "naowalk: Boost headers not found - naowalk_sim and the sim tests are skipped")
  return()
endif()
message(STATUS "naowalk: MuJoCo found: ${MUJOCO_LIBRARY}")

if(NOT TARGET naowalk_mujoco)
  add_library(naowalk_mujoco UNKNOWN IMPORTED)
  set_target_properties(naowalk_mujoco PROPERTIES
    IMPORTED_LOCATION ${MUJOCO_LIBRARY}
    INTERFACE_INCLUDE_DIRECTORIES ${MUJOCO_INCLUDE_DIR})
endif()

add_library(naowalk_sim
  ${CMAKE_CURRENT_SOURCE_DIR}/sim_parameters.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/sim_robot.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/joint_response.cpp)
target_include_directories(naowalk_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(naowalk_sim PUBLIC naowalk::naowalk naowalk_mujoco PRIVATE Boost::headers)
# Build-time locations of the model and the documented defaults; both can be overridden at run time
# ($NAOWALK_SIM_MODEL, $NAOWALK_SIM_PARAMETERS, or the constructor / loader arguments).
target_compile_definitions(naowalk_sim PRIVATE
  NAOWALK_SIM_MODEL_PATH="${CMAKE_CURRENT_SOURCE_DIR}/model/nao.xml"
  NAOWALK_SIM_PARAMETERS_PATH="${CMAKE_CURRENT_SOURCE_DIR}/sim_parameters.ini")
naowalk_warnings(naowalk_sim)

# The device server and the scenario runner (naowalk-sim): the simulated Nao behind the LoLA socket, driving
# the real locomotion module. Part of naowalk_sim when the module library exists, so the sim tests can use
# them; without it naowalk_sim is the robot alone.
if(TARGET naowalk::module)
  target_sources(naowalk_sim PRIVATE
    ${CMAKE_CURRENT_SOURCE_DIR}/device_server.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/scenario_library.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/scenario_file.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/scenario_runner.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/scenario_outputs.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/closed_loop.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/experiments.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/sweep.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/experiment_sweeps.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/model_sensitivity.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/speed_sweep.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/speed_report.cpp)
  target_link_libraries(naowalk_sim PUBLIC naowalk::module)
  target_compile_definitions(naowalk_sim PUBLIC NAOWALK_SIM_HAS_SERVER=1)
endif()

# naowalk_render (issue 16): pictures of a run — MuJoCo's offscreen renderer in a headless EGL context, a video
# and a frame sheet through ffmpeg. Simulator side only; naowalk_sim itself stays physics-only (no GL at build
# or run time). libEGL is dlopen'ed at run time (render/headless_gl.hpp), so only its headers are needed here;
# without them (or with NAOWALK_SIM_RENDER=OFF) the library is still built and says, when asked to render,
# that this build has no rendering.
if(TARGET naowalk::module)
  option(NAOWALK_SIM_RENDER "naowalk-sim --video/--frames: headless rendering with EGL (needs EGL/egl.h)" ON)
  find_path(NAOWALK_EGL_INCLUDE_DIR EGL/egl.h)
  add_library(naowalk_render STATIC
    ${CMAKE_CURRENT_SOURCE_DIR}/render/headless_gl.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/render/renderer.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/render/ffmpeg_pipe.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/render/run_recorder.cpp)
  target_link_libraries(naowalk_render PUBLIC naowalk_sim PRIVATE ${CMAKE_DL_LIBS})
  if(NAOWALK_SIM_RENDER AND NAOWALK_EGL_INCLUDE_DIR)
    message(STATUS "naowalk: EGL headers found - naowalk-sim can render (--video, --frames)")
    target_include_directories(naowalk_render PRIVATE ${NAOWALK_EGL_INCLUDE_DIR})
    target_compile_definitions(naowalk_render PRIVATE NAOWALK_SIM_HAVE_EGL=1)
    set_property(GLOBAL PROPERTY NAOWALK_SIM_CAN_RENDER ON)
  else()
    message(STATUS "naowalk: EGL headers (EGL/egl.h, libegl-dev) not found or NAOWALK_SIM_RENDER=OFF - "
                   "naowalk-sim is built without rendering (--video reports it)")
    set_property(GLOBAL PROPERTY NAOWALK_SIM_CAN_RENDER OFF)
  endif()
  naowalk_warnings(naowalk_render)
endif()
