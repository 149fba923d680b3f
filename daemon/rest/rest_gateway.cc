#include "daemon/rest/rest_gateway.h"

#include <httplib.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>

#include "absl/strings/str_cat.h"
#include "daemon/runtime/log.h"
#include "daemon/service/validate.h"
#include "google/protobuf/util/json_util.h"

namespace seekmap::rest {
namespace {

using google::protobuf::Message;

int HttpStatusFor(absl::StatusCode code) {
  switch (code) {
    case absl::StatusCode::kOk:
      return 200;
    case absl::StatusCode::kInvalidArgument:
    case absl::StatusCode::kFailedPrecondition:
    case absl::StatusCode::kOutOfRange:
      return 400;
    case absl::StatusCode::kUnauthenticated:
      return 401;
    case absl::StatusCode::kPermissionDenied:
      return 403;
    case absl::StatusCode::kNotFound:
      return 404;
    case absl::StatusCode::kAlreadyExists:
    case absl::StatusCode::kAborted:
      return 409;
    case absl::StatusCode::kResourceExhausted:
      return 429;
    case absl::StatusCode::kCancelled:
      return 499;
    case absl::StatusCode::kUnimplemented:
      return 501;
    case absl::StatusCode::kUnavailable:
      return 503;
    case absl::StatusCode::kDeadlineExceeded:
      return 504;
    default:
      return 500;
  }
}

const char* CodeName(absl::StatusCode code) {
  static constexpr const char* kNames[] = {"OK",
                                           "CANCELLED",
                                           "UNKNOWN",
                                           "INVALID_ARGUMENT",
                                           "DEADLINE_EXCEEDED",
                                           "NOT_FOUND",
                                           "ALREADY_EXISTS",
                                           "PERMISSION_DENIED",
                                           "RESOURCE_EXHAUSTED",
                                           "FAILED_PRECONDITION",
                                           "ABORTED",
                                           "OUT_OF_RANGE",
                                           "UNIMPLEMENTED",
                                           "INTERNAL",
                                           "UNAVAILABLE",
                                           "DATA_LOSS",
                                           "UNAUTHENTICATED"};
  const auto i = static_cast<size_t>(code);
  return i < std::size(kNames) ? kNames[i] : "UNKNOWN";
}

std::string JsonEscape(const std::string& s) {
  std::string out;
  out.reserve(s.size() + 8);
  for (unsigned char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  return out;
}

void SendStatus(const absl::Status& status, httplib::Response& res, int http_override = 0) {
  res.status = http_override ? http_override : HttpStatusFor(status.code());
  res.set_content(absl::StrCat("{\"code\": ", static_cast<int>(status.code()), ", \"status\": \"",
                               CodeName(status.code()), "\", \"message\": \"",
                               JsonEscape(std::string(status.message())), "\"}\n"),
                  "application/json");
}

void SendMessage(const Message& msg, httplib::Response& res) {
  std::string json;
  google::protobuf::util::JsonPrintOptions options;
  options.always_print_primitive_fields = true;
  options.add_whitespace = false;
  auto st = google::protobuf::util::MessageToJsonString(msg, &json, options);
  if (!st.ok()) {
    SendStatus(absl::Status(absl::StatusCode::kInternal, "cannot encode response as JSON"), res);
    return;
  }
  json += '\n';
  res.status = 200;
  res.set_content(json, "application/json");
}

// Parses the request body (empty = {}) into `msg`; false after sending 400.
bool ParseBody(const httplib::Request& req, Message* msg, httplib::Response& res) {
  if (req.body.empty()) return true;
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  auto st = google::protobuf::util::JsonStringToMessage(req.body, msg, options);
  if (!st.ok()) {
    SendStatus(absl::Status(absl::StatusCode::kInvalidArgument,
                            absl::StrCat("body: not a valid JSON ", msg->GetTypeName(), ": ",
                                         std::string(st.message()))),
               res);
    return false;
  }
  return true;
}

// Parses a decimal uint64 path parameter; false after sending 400.
bool ParseId(const std::string& text, const char* field, uint64_t* out, httplib::Response& res) {
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, *out);
  if (ec != std::errc() || ptr != end) {
    SendStatus(absl::Status(absl::StatusCode::kInvalidArgument,
                            absl::StrCat(field, ": '", text, "' is not a decimal id")),
               res);
    return false;
  }
  return true;
}

using Handler = std::function<void(const httplib::Request&, httplib::Response&)>;

// Wraps a route so that no exception escapes into the HTTP server.
Handler Safe(Handler h) {
  return [h = std::move(h)](const httplib::Request& req, httplib::Response& res) {
    try {
      h(req, res);
    } catch (const std::exception& e) {
      runtime::LogError(absl::StrCat("REST ", req.method, " ", req.path, ": ", e.what()));
      SendStatus(absl::Status(absl::StatusCode::kInternal, "internal error"), res);
    } catch (...) {
      SendStatus(absl::Status(absl::StatusCode::kInternal, "internal error"), res);
    }
  };
}

// A route whose request is the JSON body and whose response is the reply.
template <typename Service, typename Req, typename Resp>
Handler Call(
    absl::Status (Service::*method)(const Req&, Resp*) noexcept, Service* api,
    std::function<bool(const httplib::Request&, Req*, httplib::Response&)> from_path = nullptr) {
  return Safe([=](const httplib::Request& http_req, httplib::Response& res) {
    Req req;
    if (!ParseBody(http_req, &req, res)) return;
    if (from_path && !from_path(http_req, &req, res)) return;
    Resp resp;
    const absl::Status status = (api->*method)(req, &resp);
    if (!status.ok()) {
      SendStatus(status, res);
      return;
    }
    SendMessage(resp, res);
  });
}

// One message as a line of JSON on a streamed (NDJSON) response; false
// when the client has gone away.
bool WriteJsonLine(const google::protobuf::Message& message, httplib::DataSink& sink) {
  std::string line;
  google::protobuf::util::JsonPrintOptions options;
  if (!google::protobuf::util::MessageToJsonString(message, &line, options).ok()) return false;
  line.push_back('\n');
  return sink.is_writable() && sink.write(line.data(), line.size());
}

}  // namespace

RestGateway::RestGateway(const rpc::Services& services, Options options)
    : services_(services), options_(options), server_(std::make_unique<httplib::Server>()) {}

RestGateway::~RestGateway() { Stop(); }

void RestGateway::RegisterRoutes() {
  httplib::Server& s = *server_;
  service::RobotService* robot = services_.robot;
  service::RoomService* rooms = services_.rooms;
  service::ObjectService* objects = services_.objects;
  service::MapService* maps = services_.maps;
  service::SearchService* search = services_.search;
  const auto room_id = [](const httplib::Request& r, auto* req, httplib::Response& res) {
    uint64_t id = 0;
    if (!ParseId(r.matches[1], "room_id", &id, res)) return false;
    req->set_room_id(id);
    return true;
  };
  const auto object_id = [](const httplib::Request& r, auto* req, httplib::Response& res) {
    uint64_t id = 0;
    if (!ParseId(r.matches[1], "object_id", &id, res)) return false;
    req->set_object_id(id);
    return true;
  };
  const auto map_name = [](const httplib::Request& r, auto* req, httplib::Response&) {
    req->set_name(r.matches[1]);
    return true;
  };

  s.Get("/v1/status", Call(&service::RobotService::GetStatus, robot));
  s.Get("/v1/health", Safe([robot](const httplib::Request&, httplib::Response& res) {
          const bool serving = robot->Serving();
          res.status = serving ? 200 : 503;
          res.set_content(
              serving ? "{\"status\": \"SERVING\"}\n" : "{\"status\": \"NOT_SERVING\"}\n",
              "application/json");
        }));

  s.Get("/v1/rooms", Call(&service::RoomService::ListRooms, rooms));
  s.Post(R"(/v1/rooms/([^/:]+):label)", Call<service::RoomService, v1::LabelRoomRequest, v1::Room>(
                                            &service::RoomService::LabelRoom, rooms, room_id));
  s.Post(R"(/v1/rooms/([^/:]+):clearLabel)",
         Call<service::RoomService, v1::ClearLabelRequest, v1::Room>(
             &service::RoomService::ClearLabel, rooms, room_id));

  s.Get("/v1/navgraph", Call(&service::RoomService::GetNavGraph, rooms));
  s.Get("/v1/rooms:at",
        Call<service::RoomService, v1::RoomAtRequest, v1::Room>(
            &service::RoomService::RoomAt, rooms,
            [](const httplib::Request& r, v1::RoomAtRequest* req, httplib::Response& res) {
              for (const char* key : {"x", "y"}) {
                const std::string text = r.get_param_value(key);
                double v = 0;
                const char* end = text.data() + text.size();
                auto [ptr, ec] = std::from_chars(text.data(), end, v);
                if (text.empty() || ec != std::errc() || ptr != end) {
                  SendStatus(absl::Status(absl::StatusCode::kInvalidArgument,
                                          absl::StrCat(key, ": '", text,
                                                       "' is not a number (rooms:at?x=..&y=..)")),
                             res);
                  return false;
                }
                (key[0] == 'x') ? req->set_x_m(v) : req->set_y_m(v);
              }
              return true;
            }));
  s.Post("/v1/places", Call(&service::RoomService::AddPlace, rooms));
  s.Get("/v1/map", Call<service::MapService, v1::GetMapRequest, v1::GetMapResponse>(
                       &service::MapService::GetMap, maps,
                       [](const httplib::Request& r, v1::GetMapRequest* req, httplib::Response&) {
                         if (r.get_param_value("format") == "pgm") {
                           req->set_format(v1::MAP_IMAGE_FORMAT_PGM);
                         }
                         return true;
                       }));
  for (const char* ext : {"png", "pgm"}) {
    const bool pgm = ext[1] == 'g' && ext[2] == 'm';
    s.Get(absl::StrCat("/v1/map.", ext),
          Safe([maps, pgm](const httplib::Request&, httplib::Response& res) {
            v1::GetMapRequest req;
            req.set_format(pgm ? v1::MAP_IMAGE_FORMAT_PGM : v1::MAP_IMAGE_FORMAT_PNG);
            v1::GetMapResponse map;
            const absl::Status st = maps->GetMap(req, &map);
            if (!st.ok()) {
              SendStatus(st, res);
              return;
            }
            res.set_content(map.image(), pgm ? "image/x-portable-graymap" : "image/png");
          }));
  }
  s.Get("/v1/map:export", Call(&service::MapService::ExportMap, maps));
  s.Get("/v1/objects", Call(&service::ObjectService::ListObjects, objects));
  s.Post("/v1/objects:teach", Call(&service::ObjectService::TeachObject, objects));
  s.Post("/v1/objects:detect", Call(&service::ObjectService::DetectObjects, objects));
  s.Get(R"(/v1/objects:byName/(.+))",
        Call<service::ObjectService, v1::GetObjectRequest, v1::Object>(
            &service::ObjectService::GetObject, objects,
            [](const httplib::Request& r, v1::GetObjectRequest* req, httplib::Response&) {
              req->set_name(r.matches[1]);
              return true;
            }));
  s.Get(R"(/v1/objects/([^/:]+))", Call<service::ObjectService, v1::GetObjectRequest, v1::Object>(
                                       &service::ObjectService::GetObject, objects, object_id));
  s.Post(R"(/v1/objects/([^/:]+):rename)",
         Call<service::ObjectService, v1::RenameObjectRequest, v1::Object>(
             &service::ObjectService::RenameObject, objects, object_id));
  s.Delete(R"(/v1/objects/([^/:]+))",
           Call<service::ObjectService, v1::DeleteObjectRequest, v1::DeleteObjectResponse>(
               &service::ObjectService::DeleteObject, objects, object_id));

  s.Get("/v1/trajectory",
        Call<service::MapService, v1::GetTrajectoryRequest, v1::GetTrajectoryResponse>(
            &service::MapService::GetTrajectory, maps,
            [](const httplib::Request& r, v1::GetTrajectoryRequest* req, httplib::Response& res) {
              uint64_t v = 0;
              if (r.has_param("stride")) {
                if (!ParseId(r.get_param_value("stride"), "stride", &v, res)) return false;
                req->set_stride(static_cast<uint32_t>(std::min<uint64_t>(v, UINT32_MAX)));
              }
              if (r.has_param("max_poses")) {
                if (!ParseId(r.get_param_value("max_poses"), "max_poses", &v, res)) return false;
                req->set_max_poses(static_cast<uint32_t>(std::min<uint64_t>(v, UINT32_MAX)));
              }
              return true;
            }));
  // Pose stream as newline-delimited JSON over a chunked response; ends when
  // the client disconnects or the daemon stops.
  s.Get("/v1/pose:stream", Safe([robot](const httplib::Request& r, httplib::Response& res) {
          v1::StreamPoseRequest req;
          if (r.has_param("rate_hz")) {
            const std::string text = r.get_param_value("rate_hz");
            double rate = 0;
            const char* end = text.data() + text.size();
            auto [ptr, ec] = std::from_chars(text.data(), end, rate);
            if (ec != std::errc() || ptr != end) {
              SendStatus(absl::Status(absl::StatusCode::kInvalidArgument,
                                      absl::StrCat("rate_hz: '", text, "' is not a number")),
                         res);
              return;
            }
            req.set_rate_hz(rate);
          }
          // Refused before the stream's 200 goes out.
          if (const absl::Status valid = service::Validate(req); !valid.ok()) {
            SendStatus(valid, res);
            return;
          }
          res.set_chunked_content_provider(
              "application/x-ndjson", [robot, req](size_t, httplib::DataSink& sink) {
                // Runs until the client goes away (write fails) or shutdown;
                // the request was validated before the stream began.
                (void)robot->StreamPose(
                    req, [&sink](const v1::PoseUpdate& u) { return WriteJsonLine(u, sink); },
                    [] { return false; });
                sink.done();
                return true;
              });
        }));

  s.Post("/v1/searches", Call(&service::SearchService::StartSearch, search));
  s.Post("/v1/searches:cancel", Call(&service::SearchService::CancelSearch, search));
  const auto search_id = [](const httplib::Request& r, auto* req, httplib::Response& res) {
    uint64_t id = 0;
    if (!ParseId(r.matches[1], "search_id", &id, res)) return false;
    req->set_search_id(id);
    return true;
  };
  s.Get(R"(/v1/searches/([^/:]+))", Call<service::SearchService, v1::GetSearchRequest, v1::Search>(
                                        &service::SearchService::GetSearch, search, search_id));
  // The search's progress as newline-delimited JSON, ending with its final
  // state (or when the client goes away).
  s.Get(R"(/v1/searches/([^/:]+):watch)",
        Safe([search](const httplib::Request& r, httplib::Response& res) {
          v1::WatchSearchRequest req;
          uint64_t id = 0;
          if (!ParseId(r.matches[1], "search_id", &id, res)) return;
          req.set_search_id(id);
          // Refused (unknown search) before the stream's 200 goes out.
          v1::GetSearchRequest get;
          get.set_search_id(id);
          v1::Search current;
          if (const absl::Status st = search->GetSearch(get, &current); !st.ok()) {
            SendStatus(st, res);
            return;
          }
          res.set_chunked_content_provider(
              "application/x-ndjson", [search, req](size_t, httplib::DataSink& sink) {
                (void)search->WatchSearch(
                    req, [&sink](const v1::Search& m) { return WriteJsonLine(m, sink); },
                    [] { return false; });
                sink.done();
                return true;
              });
        }));
  s.Get(R"(/v1/objects:whereIs/(.+))",
        Call<service::SearchService, v1::WhereIsRequest, v1::ObjectPlace>(
            &service::SearchService::WhereIs, search,
            [](const httplib::Request& r, v1::WhereIsRequest* req, httplib::Response&) {
              req->set_name(r.matches[1]);
              req->set_include_sightings(r.get_param_value("sightings") == "true");
              req->set_include_crops(r.get_param_value("crops") == "true");
              return true;
            }));
  s.Get(R"(/v1/objects:fetchGoal/(.+))",
        Call<service::SearchService, v1::FetchGoalRequest, v1::FetchGoalResponse>(
            &service::SearchService::FetchGoal, search,
            [](const httplib::Request& r, v1::FetchGoalRequest* req, httplib::Response& res) {
              req->set_name(r.matches[1]);
              if (r.has_param("room_id")) {
                uint64_t room = 0;
                if (!ParseId(r.get_param_value("room_id"), "room_id", &room, res)) return false;
                req->set_room_id(room);
              }
              if (r.has_param("standoff_m")) {
                const std::string text = r.get_param_value("standoff_m");
                double v = 0;
                const char* end = text.data() + text.size();
                auto [ptr, ec] = std::from_chars(text.data(), end, v);
                if (ec != std::errc() || ptr != end) {
                  SendStatus(absl::Status(absl::StatusCode::kInvalidArgument,
                                          absl::StrCat("standoff_m: '", text, "' is not a number")),
                             res);
                  return false;
                }
                req->set_standoff_m(v);
              }
              return true;
            }));
  s.Get(R"(/v1/rooms/([^/:]+)/objects)",
        Call<service::SearchService, v1::ListRoomObjectsRequest, v1::ListRoomObjectsResponse>(
            &service::SearchService::ListRoomObjects, search, room_id));

  s.Get("/v1/maps", Call(&service::MapService::ListMaps, maps));
  s.Post("/v1/maps:save", Call(&service::MapService::SaveMap, maps));
  s.Post("/v1/maps:new", Call(&service::MapService::NewMap, maps));
  s.Post(R"(/v1/maps/([^/:]+):load)", Call<service::MapService, v1::LoadMapRequest, v1::MapInfo>(
                                          &service::MapService::LoadMap, maps, map_name));
  s.Delete(R"(/v1/maps/([^/:]+))",
           Call<service::MapService, v1::DeleteMapRequest, v1::DeleteMapResponse>(
               &service::MapService::DeleteMap, maps, map_name));

  // Unknown routes and httplib's own errors (413 for an oversize body) get
  // the same JSON error shape.
  s.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return;
    if (res.status == 413) {
      SendStatus(absl::Status(absl::StatusCode::kResourceExhausted,
                              "request body is larger than the configured max_request_bytes"),
                 res, 413);
    } else if (res.status == 404) {
      SendStatus(absl::Status(absl::StatusCode::kNotFound,
                              absl::StrCat("no route for ", req.method, " ", req.path)),
                 res, 404);
    } else {
      const int http = res.status;
      SendStatus(absl::Status(absl::StatusCode::kInvalidArgument,
                              absl::StrCat("HTTP ", http, " for ", req.method, " ", req.path)),
                 res, http);
    }
  });
}

absl::StatusOr<int> RestGateway::Start(const std::string& address) {
  const size_t colon = address.rfind(':');
  if (colon == std::string::npos) {
    return absl::InvalidArgumentError(absl::StrCat("rest_listen: bad address '", address, "'"));
  }
  std::string host = address.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  const int port = std::stoi(address.substr(colon + 1));
  RegisterRoutes();
  const size_t threads = options_.threads;
  server_->new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  server_->set_payload_max_length(options_.max_request_bytes);
  server_->set_read_timeout(10, 0);
  server_->set_write_timeout(10, 0);
  int bound = -1;
  if (port == 0) {
    bound = server_->bind_to_any_port(host);
  } else if (server_->bind_to_port(host, port)) {
    bound = port;
  }
  if (bound <= 0) {
    return absl::UnavailableError(
        absl::StrCat("rest_listen: cannot listen on ", address, " (in use or not allowed)"));
  }
  thread_ = std::thread([this] { server_->listen_after_bind(); });
  // httplib's stop() is a no-op until the listen loop has started, so a
  // stop right after Start would hang the join: wait for the loop.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (!server_->is_running() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (!server_->is_running()) {
    return absl::UnavailableError(
        absl::StrCat("rest_listen: server on ", address, " did not start"));
  }
  return bound;
}

void RestGateway::Stop() {
  if (thread_.joinable()) {
    server_->stop();
    thread_.join();
  }
}

}  // namespace seekmap::rest
