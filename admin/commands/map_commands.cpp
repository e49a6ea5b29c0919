// vlp-admin map upload | download | list | delete.
#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>

#include "admin/commands/command_context.h"
#include "admin/exit_codes.h"
#include "admin/text_table.h"
#include "proto/conversions.h"
#include "recording/map_file.h"

namespace vlp::admin {
namespace {

int upload(CommandContext& ctx, const std::filesystem::path& file) {
  // Validated here first (ids, finite values, same-view frequency gaps), so
  // a bad file is reported with its line and field rather than as a bare
  // refusal from the server.
  Expected<LedMap> map = read_map_file(file);
  if (!map.ok()) {
    ctx.err << "vlp-admin: " << map.error().message << "\n";
    return kExitBadFile;
  }
  v1::AdminRequest request;
  *request.mutable_map_put()->mutable_map() = proto::ToProto(*map);
  v1::AdminReply reply;
  if (int code = call_server(ctx, request, &reply); code != kExitOk) return code;
  const v1::MapSummary& summary = reply.map_summary();
  ctx.out << "uploaded map of '" << summary.building() << "': version " << summary.version() << ", "
          << summary.led_count() << " LEDs\n";
  return kExitOk;
}

int download(CommandContext& ctx, const std::string& building, const std::string& output) {
  v1::AdminRequest request;
  request.mutable_map_get()->set_building(building);
  v1::AdminReply reply;
  if (int code = call_server(ctx, request, &reply); code != kExitOk) return code;
  // The server validated the map with its own options when it was
  // uploaded; here only what any map must satisfy is checked.
  Expected<LedMap> map = proto::FromProto(reply.map(), MapValidationOptions{0.0, 0.0});
  if (!map.ok()) {
    ctx.err << "vlp-admin: the server sent an invalid map: " << map.error().message << "\n";
    return kExitConnection;
  }
  if (output.empty() || output == "-") {
    ctx.out << map_to_json(*map);
    return kExitOk;
  }
  if (Status s = write_map_file(output, *map); !s.ok()) {
    ctx.err << "vlp-admin: " << s.error().message << "\n";
    return kExitBadFile;
  }
  ctx.err << "vlp-admin: wrote map of '" << map->building << "' version " << reply.map().version() << " ("
          << map->leds.size() << " LEDs) to " << output << "\n";
  return kExitOk;
}

int list(CommandContext& ctx) {
  v1::AdminRequest request;
  request.mutable_map_list();
  v1::AdminReply reply;
  if (int code = call_server(ctx, request, &reply); code != kExitOk) return code;
  Table table({{"BUILDING"}, {"VERSION", Table::Align::kRight}, {"LEDS", Table::Align::kRight}, {"UPDATED (UTC)"}});
  for (const v1::MapSummary& map : reply.map_list().maps()) {
    table.add_row({map.building(), std::to_string(map.version()), std::to_string(map.led_count()),
                   format_utc(map.updated_unix_ns())});
  }
  if (table.rows() == 0) {
    ctx.err << "vlp-admin: the server has no maps\n";
    return kExitOk;
  }
  table.print(ctx.out);
  return kExitOk;
}

int remove(CommandContext& ctx, const std::string& building) {
  v1::AdminRequest request;
  request.mutable_map_delete()->set_building(building);
  v1::AdminReply reply;
  if (int code = call_server(ctx, request, &reply); code != kExitOk) return code;
  ctx.out << "deleted map of '" << building << "'\n";
  return kExitOk;
}

}  // namespace

void register_map_commands(CLI::App& app, CommandContext& ctx) {
  CLI::App* map = app.add_subcommand("map", "upload, download, list and delete building maps");
  map->require_subcommand(1);

  // Options live as long as the app: the callbacks below read them after
  // parsing, so they are owned by shared pointers the lambdas keep.
  auto file = std::make_shared<std::string>();
  CLI::App* up = map->add_subcommand("upload", "validate a map file (map-file format) and make it the building's next version");
  up->add_option("FILE", *file, "map.json in the map-file format")->required();
  up->callback([&ctx, file] { ctx.action = [&ctx, file] { return upload(ctx, *file); }; });

  auto building = std::make_shared<std::string>();
  auto output = std::make_shared<std::string>();
  CLI::App* down = map->add_subcommand("download", "fetch a building's current map");
  down->add_option("BUILDING", *building, "building name")->required();
  down->add_option("-o,--output", *output, "write to FILE (atomically) instead of standard output");
  down->callback([&ctx, building, output] { ctx.action = [&ctx, building, output] { return download(ctx, *building, *output); }; });

  CLI::App* ls = map->add_subcommand("list", "list buildings with their map version and LED count");
  ls->callback([&ctx] { ctx.action = [&ctx] { return list(ctx); }; });

  auto doomed = std::make_shared<std::string>();
  CLI::App* del = map->add_subcommand("delete", "remove a building's map (its version history stays on the server)");
  del->add_option("BUILDING", *doomed, "building name")->required();
  del->callback([&ctx, doomed] { ctx.action = [&ctx, doomed] { return remove(ctx, *doomed); }; });
}

}  // namespace vlp::admin
