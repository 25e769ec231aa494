# Warnings for project code only; third-party headers are included as SYSTEM by their imported targets.
function(sarbench_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                           -Wcast-align -Woverloaded-virtual)
  # GCC 12 reports false -Wrestrict positives inside std::string concatenation (GCC bug 105651).
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wno-restrict)
  endif()
  if(SARBENCH_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# sarbench_library(NAME SOURCES ... PUBLIC_DEPS ... PRIVATE_DEPS ...)
# Defines sarbench_<NAME> with the alias sarbench::<NAME>, public headers in <NAME>/include.
function(sarbench_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(sarbench_${name} STATIC ${ARG_SOURCES})
  add_library(sarbench::${name} ALIAS sarbench_${name})
  set_target_properties(sarbench_${name} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON)
  target_include_directories(sarbench_${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                     $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                                              PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(sarbench_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  sarbench_set_warnings(sarbench_${name})
  if(SARBENCH_INSTALL)
    install(TARGETS sarbench_${name} EXPORT sarbench-targets
            ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development)
    install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
            COMPONENT development)
  endif()
endfunction()

# Executables that link both OMPL and Open3D must find OMPL's own Eigen template instances first: Open3D's
# shared library exports Eigen symbols compiled differently, and OMPL's informed samplers (BIT*, ABIT*,
# Informed RRT*) crash inside them when the dynamic linker resolves to Open3D. CMake orders a shared library
# after the static libraries that use it (libompl after libsarbench_planners.a, itself after maps_io's
# Open3D), so the order of LINK_LIBRARIES cannot put it first; a link option placed before the objects
# does: libompl becomes the first DT_NEEDED entry and leads the symbol lookup order (checked by the test
# cli.ompl_first_in_lookup_order and by cli.plan_bitstar).
# The option is a usage requirement of sarbench_ompl (planners/CMakeLists.txt), so that an embedding
# program linking sarbench::planners gets it too; this links it directly.
function(sarbench_link_ompl_first target)
  target_link_libraries(${target} PRIVATE sarbench_ompl)
endfunction()
