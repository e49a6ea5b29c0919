#pragma once
// vlp-admin's exit codes (docs/admin-cli.md). Scripts switch on these.

namespace vlp::admin {

enum ExitCode : int {
  kExitOk = 0,
  kExitInternal = 1,    // a bug in vlp-admin
  kExitUsage = 2,       // bad command line or arguments
  kExitConnection = 3,  // connection failed, timed out, or the reply was not understood
  kExitRefused = 4,     // the server answered with a result code other than OK
  kExitBadFile = 5,     // an input file that cannot be read or is invalid; an output file that cannot be written
};

}  // namespace vlp::admin
