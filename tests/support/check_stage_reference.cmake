# ctest stage_reference_is_current: DOC must equal `GMNF stages --markdown`.
execute_process(COMMAND ${GMNF} stages --markdown OUTPUT_VARIABLE generated RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "${GMNF} stages --markdown failed (${status})")
endif()
if(NOT EXISTS ${DOC})
  message(FATAL_ERROR "${DOC} is missing; generate it: gmnf stages --markdown > docs/stages.md")
endif()
file(READ ${DOC} committed)
if(NOT committed STREQUAL generated)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/stages.generated.md "${generated}")
  message(FATAL_ERROR "${DOC} differs from `gmnf stages --markdown` (written to "
                      "${CMAKE_CURRENT_BINARY_DIR}/stages.generated.md); regenerate it: "
                      "build/bin/gmnf stages --markdown > docs/stages.md")
endif()
message(STATUS "${DOC} is current")
