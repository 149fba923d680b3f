#include "daemon/rest_gateway.h"

#include <httplib.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>

#include "absl/strings/str_cat.h"
#include "daemon/log.h"
#include "google/protobuf/util/json_util.h"

namespace seekmap::daemon {
namespace {

using google::protobuf::Message;

int HttpStatusFor(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK:
      return 200;
    case grpc::StatusCode::INVALID_ARGUMENT:
    case grpc::StatusCode::FAILED_PRECONDITION:
    case grpc::StatusCode::OUT_OF_RANGE:
      return 400;
    case grpc::StatusCode::UNAUTHENTICATED:
      return 401;
    case grpc::StatusCode::PERMISSION_DENIED:
      return 403;
    case grpc::StatusCode::NOT_FOUND:
      return 404;
    case grpc::StatusCode::ALREADY_EXISTS:
    case grpc::StatusCode::ABORTED:
      return 409;
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return 429;
    case grpc::StatusCode::CANCELLED:
      return 499;
    case grpc::StatusCode::UNIMPLEMENTED:
      return 501;
    case grpc::StatusCode::UNAVAILABLE:
      return 503;
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return 504;
    default:
      return 500;
  }
}

const char* CodeName(grpc::StatusCode code) {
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

void SendStatus(const grpc::Status& status, httplib::Response& res, int http_override = 0) {
  res.status = http_override ? http_override : HttpStatusFor(status.error_code());
  res.set_content(absl::StrCat("{\"code\": ", static_cast<int>(status.error_code()),
                               ", \"status\": \"", CodeName(status.error_code()),
                               "\", \"message\": \"", JsonEscape(status.error_message()), "\"}\n"),
                  "application/json");
}

void SendMessage(const Message& msg, httplib::Response& res) {
  std::string json;
  google::protobuf::util::JsonPrintOptions options;
  options.always_print_primitive_fields = true;
  options.add_whitespace = false;
  auto st = google::protobuf::util::MessageToJsonString(msg, &json, options);
  if (!st.ok()) {
    SendStatus(grpc::Status(grpc::StatusCode::INTERNAL, "cannot encode response as JSON"), res);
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
    SendStatus(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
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
    SendStatus(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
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
      LogError(absl::StrCat("REST ", req.method, " ", req.path, ": ", e.what()));
      SendStatus(grpc::Status(grpc::StatusCode::INTERNAL, "internal error"), res);
    } catch (...) {
      SendStatus(grpc::Status(grpc::StatusCode::INTERNAL, "internal error"), res);
    }
  };
}

// A route whose request is the JSON body and whose response is the reply.
template <typename Req, typename Resp>
Handler Call(
    grpc::Status (SeekmapApi::*method)(const Req&, Resp*) noexcept, SeekmapApi* api,
    std::function<bool(const httplib::Request&, Req*, httplib::Response&)> from_path = nullptr) {
  return Safe([=](const httplib::Request& http_req, httplib::Response& res) {
    Req req;
    if (!ParseBody(http_req, &req, res)) return;
    if (from_path && !from_path(http_req, &req, res)) return;
    Resp resp;
    const grpc::Status status = (api->*method)(req, &resp);
    if (!status.ok()) {
      SendStatus(status, res);
      return;
    }
    SendMessage(resp, res);
  });
}

}  // namespace

RestGateway::RestGateway(SeekmapApi* api, Options options)
    : api_(api), options_(options), server_(std::make_unique<httplib::Server>()) {}

RestGateway::~RestGateway() { Stop(); }

void RestGateway::RegisterRoutes() {
  httplib::Server& s = *server_;
  SeekmapApi* api = api_;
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

  s.Get("/v1/status", Call(&SeekmapApi::GetStatus, api));
  s.Get("/v1/health", Safe([api](const httplib::Request&, httplib::Response& res) {
          const bool serving = api->Serving();
          res.status = serving ? 200 : 503;
          res.set_content(
              serving ? "{\"status\": \"SERVING\"}\n" : "{\"status\": \"NOT_SERVING\"}\n",
              "application/json");
        }));

  s.Get("/v1/rooms", Call(&SeekmapApi::ListRooms, api));
  s.Post(R"(/v1/rooms/([^/:]+):label)",
         Call<v1::LabelRoomRequest, v1::Room>(&SeekmapApi::LabelRoom, api, room_id));
  s.Post(R"(/v1/rooms/([^/:]+):clearLabel)",
         Call<v1::ClearLabelRequest, v1::Room>(&SeekmapApi::ClearLabel, api, room_id));

  s.Get("/v1/navgraph", Call(&SeekmapApi::GetNavGraph, api));
  s.Get("/v1/rooms:at",
        Call<v1::RoomAtRequest, v1::Room>(
            &SeekmapApi::RoomAt, api,
            [](const httplib::Request& r, v1::RoomAtRequest* req, httplib::Response& res) {
              for (const char* key : {"x", "y"}) {
                const std::string text = r.get_param_value(key);
                double v = 0;
                const char* end = text.data() + text.size();
                auto [ptr, ec] = std::from_chars(text.data(), end, v);
                if (text.empty() || ec != std::errc() || ptr != end) {
                  SendStatus(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                                          absl::StrCat(key, ": '", text,
                                                       "' is not a number (rooms:at?x=..&y=..)")),
                             res);
                  return false;
                }
                (key[0] == 'x') ? req->set_x_m(v) : req->set_y_m(v);
              }
              return true;
            }));
  s.Post("/v1/places", Call(&SeekmapApi::AddPlace, api));
  s.Get("/v1/map", Call<v1::GetMapRequest, v1::GetMapResponse>(
                       &SeekmapApi::GetMap, api,
                       [](const httplib::Request& r, v1::GetMapRequest* req, httplib::Response&) {
                         if (r.get_param_value("format") == "pgm") {
                           req->set_format(v1::MAP_IMAGE_FORMAT_PGM);
                         }
                         return true;
                       }));
  for (const char* ext : {"png", "pgm"}) {
    const bool pgm = ext[1] == 'g' && ext[2] == 'm';
    s.Get(absl::StrCat("/v1/map.", ext),
          Safe([api, pgm](const httplib::Request&, httplib::Response& res) {
            v1::GetMapRequest req;
            req.set_format(pgm ? v1::MAP_IMAGE_FORMAT_PGM : v1::MAP_IMAGE_FORMAT_PNG);
            v1::GetMapResponse map;
            const grpc::Status st = api->GetMap(req, &map);
            if (!st.ok()) {
              SendStatus(st, res);
              return;
            }
            res.set_content(map.image(), pgm ? "image/x-portable-graymap" : "image/png");
          }));
  }
  s.Get("/v1/map:export", Call(&SeekmapApi::ExportMap, api));
  s.Get("/v1/objects", Call(&SeekmapApi::ListObjects, api));
  s.Post("/v1/objects:teach", Call(&SeekmapApi::TeachObject, api));
  s.Post("/v1/objects:detect", Call(&SeekmapApi::DetectObjects, api));
  s.Get(R"(/v1/objects:byName/(.+))",
        Call<v1::GetObjectRequest, v1::Object>(
            &SeekmapApi::GetObject, api,
            [](const httplib::Request& r, v1::GetObjectRequest* req, httplib::Response&) {
              req->set_name(r.matches[1]);
              return true;
            }));
  s.Get(R"(/v1/objects/([^/:]+))",
        Call<v1::GetObjectRequest, v1::Object>(&SeekmapApi::GetObject, api, object_id));
  s.Post(R"(/v1/objects/([^/:]+):rename)",
         Call<v1::RenameObjectRequest, v1::Object>(&SeekmapApi::RenameObject, api, object_id));
  s.Delete(R"(/v1/objects/([^/:]+))", Call<v1::DeleteObjectRequest, v1::DeleteObjectResponse>(
                                          &SeekmapApi::DeleteObject, api, object_id));

  s.Get("/v1/trajectory",
        Call<v1::GetTrajectoryRequest, v1::GetTrajectoryResponse>(
            &SeekmapApi::GetTrajectory, api,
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
  s.Get("/v1/pose:stream", Safe([api](const httplib::Request& r, httplib::Response& res) {
          v1::StreamPoseRequest req;
          if (r.has_param("rate_hz")) {
            const std::string text = r.get_param_value("rate_hz");
            double rate = 0;
            const char* end = text.data() + text.size();
            auto [ptr, ec] = std::from_chars(text.data(), end, rate);
            if (ec != std::errc() || ptr != end) {
              SendStatus(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                                      absl::StrCat("rate_hz: '", text, "' is not a number")),
                         res);
              return;
            }
            req.set_rate_hz(rate);
          }
          if (!std::isfinite(req.rate_hz()) || req.rate_hz() < 0.0 || req.rate_hz() > 50.0) {
            SendStatus(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                                    absl::StrCat("rate_hz: must be in 0..50, got ", req.rate_hz())),
                       res);
            return;
          }
          res.set_chunked_content_provider(
              "application/x-ndjson", [api, req](size_t, httplib::DataSink& sink) {
                // Runs until the client goes away (write fails) or shutdown.
                api->StreamPose(
                    req,
                    [&sink](const v1::PoseUpdate& u) {
                      std::string line;
                      google::protobuf::util::JsonPrintOptions options;
                      if (!google::protobuf::util::MessageToJsonString(u, &line, options).ok()) {
                        return false;
                      }
                      line.push_back('\n');
                      return sink.is_writable() && sink.write(line.data(), line.size());
                    },
                    [] { return false; });
                sink.done();
                return true;
              });
        }));

  s.Get("/v1/maps", Call(&SeekmapApi::ListMaps, api));
  s.Post("/v1/maps:save", Call(&SeekmapApi::SaveMap, api));
  s.Post("/v1/maps:new", Call(&SeekmapApi::NewMap, api));
  s.Post(R"(/v1/maps/([^/:]+):load)",
         Call<v1::LoadMapRequest, v1::MapInfo>(&SeekmapApi::LoadMap, api, map_name));
  s.Delete(R"(/v1/maps/([^/:]+))", Call<v1::DeleteMapRequest, v1::DeleteMapResponse>(
                                       &SeekmapApi::DeleteMap, api, map_name));

  // Unknown routes and httplib's own errors (413 for an oversize body) get
  // the same JSON error shape.
  s.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return;
    if (res.status == 413) {
      SendStatus(grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                              "request body is larger than the configured max_request_bytes"),
                 res, 413);
    } else if (res.status == 404) {
      SendStatus(grpc::Status(grpc::StatusCode::NOT_FOUND,
                              absl::StrCat("no route for ", req.method, " ", req.path)),
                 res, 404);
    } else {
      const int http = res.status;
      SendStatus(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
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

}  // namespace seekmap::daemon
