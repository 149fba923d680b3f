// `seekmap-eval load`: a bounded gRPC load test of seekmapd that reports
// per-RPC latency and what the daemon's real-time loops did meanwhile.
#ifndef SEEKMAP_TOOLS_EVAL_LOAD_COMMAND_H_
#define SEEKMAP_TOOLS_EVAL_LOAD_COMMAND_H_

#include <string>

namespace seekmap::eval {

// The usage text of `seekmap-eval load`, every option.
std::string LoadUsage();

// Runs `seekmap-eval load ARGS...`. argv[0] is the subcommand's name
// ("load"), argv[1..argc-1] its arguments. The report goes to stdout,
// progress and diagnostics to stderr. Returns the exit code: 0 the run
// completed without RPC errors; 1 RPC errors (the report is still printed),
// no connection, daemon start failure or interrupted (SIGINT/SIGTERM);
// 2 usage error. Not reentrant: installs SIGINT/SIGTERM handlers for the
// duration of the call.
int RunLoad(int argc, char** argv);

}  // namespace seekmap::eval

#endif  // SEEKMAP_TOOLS_EVAL_LOAD_COMMAND_H_
