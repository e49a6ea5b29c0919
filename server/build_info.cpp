#include "server/build_info.h"

#include "server/prometheus_text.h"

namespace vlp::server {

void render_build_info(std::string& out) {
  prometheus_header(out, "vlp_build_info", "gauge", "The running build: version and git describe; always 1.");
  prometheus_sample(out, "vlp_build_info",
                    prometheus_label("version", build_version()) + "," + prometheus_label("git", build_git_describe()),
                    std::uint64_t{1});
}

}  // namespace vlp::server
