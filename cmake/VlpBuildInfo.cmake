# Script mode (cmake -P), run at every build by server/CMakeLists.txt:
# writes OUT, the definitions of server/build_info.h, with the project's
# VERSION and `git describe` of SOURCE_DIR, and touches it only when its
# text changes, so that a build without a new commit relinks nothing.
#   cmake -DSOURCE_DIR=... -DVERSION=... -DOUT=... -P VlpBuildInfo.cmake
set(git "unknown")
find_program(GIT_EXECUTABLE git)
if(GIT_EXECUTABLE)
  execute_process(COMMAND ${GIT_EXECUTABLE} -C ${SOURCE_DIR} describe --always --dirty --abbrev=12
    OUTPUT_VARIABLE described OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE failed)
  if(NOT failed AND described)
    set(git "${described}")
  endif()
endif()
set(text "// Written by cmake/VlpBuildInfo.cmake at build time; not in git.
#include \"server/build_info.h\"

namespace vlp::server {

const char* build_version() { return \"${VERSION}\"; }
const char* build_git_describe() { return \"${git}\"; }

}  // namespace vlp::server
")
set(old "")
if(EXISTS ${OUT})
  file(READ ${OUT} old)
endif()
if(NOT old STREQUAL text)
  file(WRITE ${OUT} "${text}")
endif()
