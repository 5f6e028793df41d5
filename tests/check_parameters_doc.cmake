# Fails when docs/parameters.md differs from what the schema generates.
execute_process(COMMAND ${VIRIAL} parameters OUTPUT_VARIABLE generated RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "virial parameters failed")
endif()
file(READ ${DOC} written)
if(NOT generated STREQUAL written)
  message(FATAL_ERROR "docs/parameters.md is out of date: run `build/virial parameters > docs/parameters.md`")
endif()
