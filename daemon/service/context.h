#ifndef SEEKMAP_DAEMON_SERVICE_CONTEXT_H_
#define SEEKMAP_DAEMON_SERVICE_CONTEXT_H_

#include <atomic>
#include <chrono>
#include <cstdint>
#include <exception>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "daemon/runtime/log.h"
#include "daemon/runtime/object_pipeline.h"
#include "daemon/runtime/runtime.h"
#include "daemon/store/store.h"

namespace seekmap::service {

// What the services share: the store, the runtime and the daemon's facts.
// The services are the API layer: they take and return the API's messages
// with absl::Status, validate requests (validate.h), apply the rules and
// call the store or the runtime's owners; the gRPC and REST adapters only
// translate transport and status codes.
//
// Thread-safety: every service method may be called from any number of API
// threads. They never wait for a real-time loop longer than
// command_timeout, and never take a lock a loop waits for.
struct ServiceContext {
  store::Store* store = nullptr;
  runtime::Runtime* runtime = nullptr;
  std::string version;
  std::chrono::steady_clock::time_point started_steady;
  std::chrono::system_clock::time_point started_wall;
  std::chrono::milliseconds command_timeout{2000};
  // Largest mapping state a SaveMap may store, bytes (0: no limit).
  uint64_t max_map_bytes = 0;
  runtime::ObjectPipelineOptions objects;
  std::atomic<bool> shutting_down{false};

  runtime::Mapper& mapper() const { return runtime->mapper(); }
};

// Runs a service method's body: any exception becomes INTERNAL (logged), so
// that none reaches a transport.
template <typename F>
absl::Status Guard(const char* rpc, F&& body) noexcept {
  try {
    return body();
  } catch (const std::exception& e) {
    runtime::LogError(absl::StrCat(rpc, ": unexpected exception: ", e.what()));
    return absl::InternalError(absl::StrCat(rpc, ": internal error: ", e.what()));
  } catch (...) {
    runtime::LogError(absl::StrCat(rpc, ": unexpected non-standard exception"));
    return absl::InternalError(absl::StrCat(rpc, ": internal error"));
  }
}

}  // namespace seekmap::service

#endif  // SEEKMAP_DAEMON_SERVICE_CONTEXT_H_
