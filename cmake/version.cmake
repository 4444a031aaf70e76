# Writes generated/version.h (the build's version and commit, for `shaderconf --version`) at
# every build, rewriting it only when the commit changed, so that nothing recompiles otherwise.
# Run by tools/CMakeLists.txt: cmake -DSOURCE_DIR=... -DOUTPUT=... -DVERSION=... -P version.cmake
execute_process(COMMAND git -C "${SOURCE_DIR}" rev-parse --short=12 HEAD
                OUTPUT_VARIABLE commit OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR commit STREQUAL "")
  set(commit "unknown (not a git checkout)")
else()
  execute_process(COMMAND git -C "${SOURCE_DIR}" status --porcelain --untracked-files=no
                  OUTPUT_VARIABLE changes OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(NOT changes STREQUAL "")
    string(APPEND commit ", with uncommitted changes")
  endif()
endif()
set(text "#pragma once\n#define SHADERCONF_VERSION \"${VERSION}\"\n#define SHADERCONF_GIT_COMMIT \"${commit}\"\n")
if(EXISTS "${OUTPUT}")
  file(READ "${OUTPUT}" old)
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUTPUT}" "${text}")
endif()
