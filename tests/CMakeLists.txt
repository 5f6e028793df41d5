# Unit tests: one GoogleTest file per component, all in one binary run under mpirun
# with 1, 2 and 3 ranks (tests that need several ranks skip nothing: they check
# that every rank count gives the same answer).
file(GLOB UNIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
add_executable(virial_unit_tests ${UNIT_SOURCES})
target_link_libraries(virial_unit_tests PRIVATE virial_lib GTest::gtest)
target_include_directories(virial_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/unit)
target_compile_options(virial_unit_tests PRIVATE -Wall -Wextra)
# GCC 12 reports -Wmaybe-uninitialized inside its own avx512fintrin.h when Eigen's dense
# products are vectorised for AVX-512 (-march=native here); Eigen's code is not at fault
# and the dense solve is only the reference of the CG test.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/unit/test_solvers.cpp PROPERTIES COMPILE_OPTIONS
                            -Wno-maybe-uninitialized)

set(MPIRUN_FLAGS --oversubscribe)
if("$ENV{USER}" STREQUAL "root" OR "$ENV{HOME}" STREQUAL "/root")
  list(APPEND MPIRUN_FLAGS --allow-run-as-root)
endif()
set(VIRIAL_MPIRUN ${MPIEXEC_EXECUTABLE} ${MPIRUN_FLAGS} CACHE INTERNAL "")

foreach(ranks 1 2 3)
  add_test(NAME unit_np${ranks}
           COMMAND ${VIRIAL_MPIRUN} -np ${ranks} $<TARGET_FILE:virial_unit_tests>)
  set_tests_properties(unit_np${ranks} PROPERTIES PROCESSORS ${ranks} TIMEOUT 600)
endforeach()

add_subdirectory(regression)

# docs/parameters.md is generated from the schema (`virial parameters`); this keeps it so.
add_test(NAME parameters_doc_up_to_date
         COMMAND ${CMAKE_COMMAND} -DVIRIAL=$<TARGET_FILE:virial> -DDOC=${PROJECT_SOURCE_DIR}/docs/parameters.md
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_parameters_doc.cmake)
