#pragma once
// vlp-admin replay RECORDING (replay_command.cpp, docs/admin-cli.md).

namespace CLI {
class App;
}

namespace vlp::admin {

struct CommandContext;

void register_replay_command(CLI::App& app, CommandContext& ctx);

}  // namespace vlp::admin
