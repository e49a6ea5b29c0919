#pragma once
// vlp-admin's command line, separated from main() so tests run it in
// process with their own streams (and a fake server behind ctx.send).
//
// Thread safety: none.

#include <functional>
#include <ostream>

#include "admin/commands/command_context.h"

namespace vlp::admin {

// Parses argv, runs the chosen subcommand, returns its exit code
// (admin/exit_codes.h). `send`, if set, replaces the network client.
int run_cli(int argc, const char* const* argv, std::ostream& out, std::ostream& err,
            std::function<CallResult(const v1::AdminRequest&)> send = {});

}  // namespace vlp::admin
