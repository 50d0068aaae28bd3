# Writes OUT: the source tree SRC's `git describe --always --dirty --tags` as S2G_GIT_REVISION
# ("unknown" outside a git checkout). Run at every build (eval/CMakeLists.txt); it rewrites OUT only
# when the text changes, so the one file that includes it recompiles only then.
execute_process(COMMAND git -C "${SRC}" describe --always --dirty --tags
                OUTPUT_VARIABLE rev OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR rev STREQUAL "")
  set(rev "unknown")
endif()
set(text "#pragma once\n#define S2G_GIT_REVISION \"${rev}\"\n")
set(old "")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUT}" "${text}")
endif()
