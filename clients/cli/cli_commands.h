// The seekmap client's commands: one method per command, each making one RPC
// to seekmapd over a given channel and printing the answer, as aligned
// human-readable text or as protobuf JSON. Argument parsing lives in
// cli_app.h; this layer takes already-validated values.
#ifndef SEEKMAP_CLIENTS_CLI_CLI_COMMANDS_H_
#define SEEKMAP_CLIENTS_CLI_CLI_COMMANDS_H_

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "seekmap/v1/map_service.grpc.pb.h"
#include "seekmap/v1/object_service.grpc.pb.h"
#include "seekmap/v1/robot_service.grpc.pb.h"
#include "seekmap/v1/room_service.grpc.pb.h"
#include "seekmap/v1/search_service.grpc.pb.h"

namespace seekmap::cli {

// Process exit codes of the seekmap client.
inline constexpr int kExitOk = 0;
// An RPC failed, or a file could not be written.
inline constexpr int kExitFailure = 1;
// Bad command line (unknown command or option, missing or malformed argument).
inline constexpr int kExitUsage = 2;

// "NOT_FOUND" for grpc::StatusCode::NOT_FOUND; "CODE_<n>" for unknown codes.
std::string StatusCodeName(grpc::StatusCode code);

struct CommandOptions {
  // Print responses with protobuf's JSON mapping instead of text.
  bool json = false;
  // Deadline of each RPC, counted from when the call starts.
  std::chrono::milliseconds timeout{10'000};
  // The address the channel talks to, only used in messages ("cannot reach X").
  std::string server;
};

// What `object` looks up and where it writes the images. Exactly one of
// object_id (non-zero) and name is set.
struct ObjectQuery {
  uint64_t object_id = 0;
  std::string name;
  // Empty: do not save.
  std::string thumbnail_path;
  std::string mask_path;
};

// Each method returns a process exit code (kExitOk or kExitFailure), writes
// the result to `out` and diagnostics ("seekmap: GetObject failed: NOT_FOUND:
// ...") to `err`. Not thread-safe; meant for one command per process.
class Commands {
 public:
  Commands(std::shared_ptr<grpc::ChannelInterface> channel, CommandOptions options,
           std::ostream& out, std::ostream& err);
  // Holds references to the streams: neither copyable nor movable.
  Commands(const Commands&) = delete;
  Commands& operator=(const Commands&) = delete;
  Commands(Commands&&) = delete;
  Commands& operator=(Commands&&) = delete;
  ~Commands() = default;

  int Status();

  int Rooms();
  int LabelRoom(uint64_t room_id, const std::string& name);
  int ClearLabel(uint64_t room_id);

  int Objects();
  int GetObject(const ObjectQuery& query);
  int RenameObject(uint64_t object_id, const std::string& new_name);
  int DeleteObject(uint64_t object_id);

  int Maps();
  // Empty name: save into the active map.
  int SaveMap(const std::string& name, bool overwrite);
  int LoadMap(const std::string& name);
  int DeleteMap(const std::string& name);

  // Starts a search and follows it to its end (one line per change of stop
  // or objects found; the final state last). Fails (exit 1) when the search
  // fails.
  int Search(const std::vector<std::string>& names, const std::vector<uint64_t>& rooms);
  int SearchStatus();
  int CancelSearch();
  int WhereIs(const std::string& name);
  int RoomObjects(uint64_t room_id);
  // room_id 0: wherever the object is.
  int FetchGoal(const std::string& name, uint64_t room_id);

 private:
  // Prints a search as text: state, progress, objects found.
  void PrintSearch(const v1::Search& search) const;
  // A ClientContext with the configured deadline.
  [[nodiscard]] std::unique_ptr<grpc::ClientContext> NewContext() const;
  // Reports a failed RPC on err_ and returns kExitFailure.
  [[nodiscard]] int RpcFailed(std::string_view rpc, const grpc::Status& status) const;
  // Prints `message` as one JSON document on out_.
  [[nodiscard]] int PrintJson(const google::protobuf::Message& message) const;
  // Writes `bytes` to `path` (through a temporary file renamed into place, so
  // a failure never leaves a truncated image). Reports errors on err_.
  [[nodiscard]] bool SaveBytes(const std::string& what, const std::string& bytes,
                               const std::string& path) const;

  std::shared_ptr<grpc::ChannelInterface> channel_;
  CommandOptions options_;
  std::ostream& out_;
  std::ostream& err_;
  std::unique_ptr<v1::RobotService::Stub> robot_;
  std::unique_ptr<v1::RoomService::Stub> rooms_;
  std::unique_ptr<v1::ObjectService::Stub> objects_;
  std::unique_ptr<v1::MapService::Stub> maps_;
  std::unique_ptr<v1::SearchService::Stub> search_;
};

}  // namespace seekmap::cli

#endif  // SEEKMAP_CLIENTS_CLI_CLI_COMMANDS_H_
