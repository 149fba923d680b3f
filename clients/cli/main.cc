// seekmap: command-line client of seekmapd. See cli_app.h, or run
// `seekmap --help`.
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "clients/cli/cli_app.h"

#ifndef SEEKMAP_VERSION_STRING
#define SEEKMAP_VERSION_STRING "unknown"
#endif

int main(int argc, char** argv) {
  seekmap::cli::CliEnvironment env;
  // Single-threaded here, before gRPC starts any thread.
  env.default_server =
      seekmap::cli::DefaultServer(std::getenv("SEEKMAP_SERVER"));  // NOLINT(concurrency-mt-unsafe)
  env.version = SEEKMAP_VERSION_STRING;
  const std::vector<std::string> args(argv + 1, argv + argc);
  const int exit_code = seekmap::cli::RunCli(args, env, std::cout, std::cerr);
  std::cout.flush();
  return exit_code;
}
