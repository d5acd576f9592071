# cmake -DSOURCE_DIR=<repo> -DOUT=<file.cc> -P write_revision.cmake
# Writes the BuildRevision() definition (cli/revision.h), only when its text changes, so that
# a build without a new commit recompiles nothing.
execute_process(COMMAND git rev-parse --short=12 HEAD
                WORKING_DIRECTORY ${SOURCE_DIR}
                RESULT_VARIABLE rc OUTPUT_VARIABLE revision
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT rc EQUAL 0 OR NOT revision)
  set(revision "unknown")
else()
  execute_process(COMMAND git status --porcelain --untracked-files=no
                  WORKING_DIRECTORY ${SOURCE_DIR}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE changes ERROR_QUIET)
  if(rc EQUAL 0 AND NOT changes STREQUAL "")
    string(APPEND revision "-dirty")
  endif()
endif()
set(text "// Written at build time by cli/write_revision.cmake.\n#include \"cli/revision.h\"\n\nnamespace uavcr::cli {\n\nconst char* BuildRevision() { return \"${revision}\"; }\n\n}  // namespace uavcr::cli\n")
set(old "")
if(EXISTS ${OUT})
  file(READ ${OUT} old)
endif()
if(NOT old STREQUAL text)
  file(WRITE ${OUT} "${text}")
endif()
