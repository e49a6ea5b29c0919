// vlp-admin: operators' CLI for a vlp-server (docs/admin-cli.md).
#include <iostream>

#include "admin/cli.h"

int main(int argc, char** argv) { return vlp::admin::run_cli(argc, argv, std::cout, std::cerr); }
