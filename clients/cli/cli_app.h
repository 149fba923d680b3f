// The seekmap command line: parses arguments, prints usage, and runs one
// command of cli_commands.h against the chosen server.
#ifndef SEEKMAP_CLIENTS_CLI_CLI_APP_H_
#define SEEKMAP_CLIENTS_CLI_CLI_APP_H_

#include <grpcpp/grpcpp.h>

#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

namespace seekmap::cli {

inline constexpr char kDefaultServer[] = "127.0.0.1:50051";

// What the process brings from outside the arguments.
struct CliEnvironment {
  // Used when there is no --server.
  std::string default_server = kDefaultServer;
  // Printed by --version.
  std::string version = "unknown";
  // Makes the channel for an address ("host:port", "unix:/path"). Unset: an
  // insecure grpc::CreateChannel (seekmapd serves plaintext).
  std::function<std::shared_ptr<grpc::ChannelInterface>(const std::string& address)> make_channel;
};

// $SEEKMAP_SERVER when set and non-empty (pass getenv's result), else
// kDefaultServer.
std::string DefaultServer(const char* seekmap_server_env);

// The full help text, every command and option.
std::string UsageText();

// Runs `seekmap ARGS...` (`args` excludes the program name): the command's
// output on `out`, diagnostics on `err`. Returns the process exit code:
// kExitOk, kExitFailure (RPC or file error) or kExitUsage (bad command line).
int RunCli(const std::vector<std::string>& args, const CliEnvironment& env, std::ostream& out,
           std::ostream& err);

}  // namespace seekmap::cli

#endif  // SEEKMAP_CLIENTS_CLI_CLI_APP_H_
