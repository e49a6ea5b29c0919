#pragma once
// What was built: the project's version (CMakeLists.txt) and `git describe
// --always --dirty` of the source tree at build time ("unknown" without
// git). Shown by vlp-server --version and /metrics (vlp_build_info).
//
// Thread safety: constants.

#include <string>

namespace vlp::server {

const char* build_version();
const char* build_git_describe();

// vlp_build_info{version="...",git="..."} 1, with its HELP and TYPE.
void render_build_info(std::string& out);

}  // namespace vlp::server
