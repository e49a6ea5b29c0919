#include "server/descriptor_budget.h"

#include <sys/resource.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace vlp::server {

Status check_descriptor_budget(std::uint32_t max_connections, std::uint64_t soft_limit) {
  const std::uint64_t needed = std::uint64_t{max_connections} + kReservedDescriptors;
  if (needed <= soft_limit) return Status::Ok();
  return make_error(ErrorCode::kInvalidArgument,
                    "max_connections " + std::to_string(max_connections) + " plus " +
                        std::to_string(kReservedDescriptors) + " descriptors for listeners, store and metrics needs " +
                        std::to_string(needed) + " descriptors, but the process may open only " +
                        std::to_string(soft_limit) + " (RLIMIT_NOFILE soft limit): lower max_connections to " +
                        std::to_string(soft_limit > kReservedDescriptors ? soft_limit - kReservedDescriptors : 0) +
                        " or raise the limit (LimitNOFILE in deploy/vlp-server.service, ulimit -n)");
}

Expected<std::uint64_t> descriptor_soft_limit() {
  rlimit limit{};
  if (::getrlimit(RLIMIT_NOFILE, &limit) != 0) {
    return make_error(ErrorCode::kIoError, std::string("getrlimit(RLIMIT_NOFILE): ") + std::strerror(errno));
  }
  return static_cast<std::uint64_t>(limit.rlim_cur);
}

Expected<std::uint64_t> raise_descriptor_soft_limit() {
  rlimit limit{};
  if (::getrlimit(RLIMIT_NOFILE, &limit) != 0) {
    return make_error(ErrorCode::kIoError, std::string("getrlimit(RLIMIT_NOFILE): ") + std::strerror(errno));
  }
  if (limit.rlim_cur < limit.rlim_max) {
    rlimit raised = limit;
    raised.rlim_cur = limit.rlim_max;
    if (::setrlimit(RLIMIT_NOFILE, &raised) == 0) return static_cast<std::uint64_t>(raised.rlim_cur);
  }
  return static_cast<std::uint64_t>(limit.rlim_cur);
}

}  // namespace vlp::server
