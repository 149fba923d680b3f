#include "core/pose_graph/testing/g2o_graph.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <system_error>
#include <utility>

#include "Eigen/Eigenvalues"
#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/common/text_fields.h"

namespace seekmap::pose_graph::testing {
namespace {

// The numeric fields of an edge after `from` and `to`.
constexpr const char* kEdgeFieldNames[] = {"dx",  "dy",  "dtheta", "I11", "I12",
                                           "I13", "I22", "I23",    "I33", "scale"};

bool ParseId(std::string_view field, int64_t* value) {
  const char* end = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(field.data(), end, *value);
  return ec == std::errc() && ptr == end && *value >= 0;
}

// Parses one record into `graph`; a message (without the location) when it
// is malformed. Node ids of edges and FIX records are checked later, when
// every vertex is known: `pending_ids` collects (line, id) pairs.
class Parser {
 public:
  explicit Parser(G2oGraph* graph) : graph_(graph) {}

  // "" when the line is fine.
  std::string ParseLine(int line_number, std::string_view line) {
    const std::vector<std::string_view> f = SplitWhitespaceFields(line);
    if (f.empty() || f[0].front() == '#') return "";
    const std::string_view tag = f[0];
    if (tag == "VERTEX_SE2") return ParseVertex(f);
    if (tag == "FIX") return ParseFix(line_number, f);
    if (tag == "EDGE_SE2") return ParseEdge(line_number, f, /*huber=*/false);
    if (tag == "EDGE_SE2_HUBER") return ParseEdge(line_number, f, /*huber=*/true);
    return absl::StrCat("unsupported record \"", std::string(tag),
                        "\" (expected VERTEX_SE2, FIX, EDGE_SE2 or EDGE_SE2_HUBER)");
  }

  // Checks the node ids recorded by FIX and EDGE records against the
  // vertices; on error sets `*line_number` to the offending line.
  std::string CheckIds(int* line_number) const {
    const int64_t n = static_cast<int64_t>(graph_->initial.size());
    for (const auto& [line, id] : pending_ids_) {
      if (id >= n) {
        *line_number = line;
        return absl::StrCat("unknown node id ", id, " (vertices are 0..", n - 1, ")");
      }
    }
    return "";
  }

 private:
  static std::string FieldCount(std::string_view tag, size_t expected, size_t got) {
    return absl::StrCat(std::string(tag), " needs ", expected, " fields after the tag, got ", got);
  }

  std::string ParseVertex(const std::vector<std::string_view>& f) {
    if (f.size() != 5) return FieldCount(f[0], 4, f.size() - 1);
    int64_t id = 0;
    if (!ParseId(f[1], &id)) return absl::StrCat("bad vertex id \"", std::string(f[1]), "\"");
    const int64_t expected = static_cast<int64_t>(graph_->initial.size());
    if (id != expected) {
      return absl::StrCat("vertex id ", id, " out of order: expected ", expected,
                          " (ids must be 0, 1, 2, ... in file order)");
    }
    std::array<double, 3> v{};
    for (int k = 0; k < 3; ++k) {
      if (!ParseFiniteDouble(f[2 + k], &v[k])) {
        return absl::StrCat("bad vertex coordinate \"", std::string(f[2 + k]), "\"");
      }
    }
    graph_->initial.push_back({v[0], v[1], v[2]});
    return "";
  }

  std::string ParseFix(int line_number, const std::vector<std::string_view>& f) {
    if (f.size() != 2) return FieldCount(f[0], 1, f.size() - 1);
    int64_t id = 0;
    if (!ParseId(f[1], &id)) return absl::StrCat("bad node id \"", std::string(f[1]), "\"");
    pending_ids_.push_back({line_number, id});
    if (std::find(graph_->fixed.begin(), graph_->fixed.end(), NodeId{id}) == graph_->fixed.end()) {
      graph_->fixed.push_back(NodeId{id});
    }
    return "";
  }

  std::string ParseEdge(int line_number, const std::vector<std::string_view>& f, bool huber) {
    const size_t expected = huber ? 12 : 11;
    if (f.size() != expected + 1) return FieldCount(f[0], expected, f.size() - 1);
    int64_t from = 0;
    int64_t to = 0;
    if (!ParseId(f[1], &from)) return absl::StrCat("bad node id \"", std::string(f[1]), "\"");
    if (!ParseId(f[2], &to)) return absl::StrCat("bad node id \"", std::string(f[2]), "\"");
    if (from == to) return absl::StrCat("edge from node ", from, " to itself");
    std::array<double, 10> v{};
    for (size_t k = 0; k + 2 < expected; ++k) {
      if (!ParseFiniteDouble(f[3 + k], &v[k])) {
        return absl::StrCat(kEdgeFieldNames[k], ": bad number \"", std::string(f[3 + k]), "\"");
      }
    }
    Constraint c;
    c.from = NodeId{from};
    c.to = NodeId{to};
    c.measurement = {v[0], v[1], v[2]};
    c.information << v[3], v[4], v[5],  //
        v[4], v[6], v[7],               //
        v[5], v[7], v[8];
    // The same tolerance as PoseGraphOptimizer::AddConstraint().
    const double scale = std::max(1.0, c.information.cwiseAbs().maxCoeff());
    const double min_eigenvalue =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(c.information, Eigen::EigenvaluesOnly)
            .eigenvalues()
            .minCoeff();
    if (min_eigenvalue < -1e-9 * scale) {
      return absl::StrCat("information matrix not positive semi-definite (smallest eigenvalue ",
                          min_eigenvalue, ")");
    }
    if (huber) {
      if (!(v[9] > 0.0)) return absl::StrCat("Huber scale must be > 0, got ", v[9]);
      c.loss = {LossType::kHuber, v[9]};
    }
    pending_ids_.push_back({line_number, from});
    pending_ids_.push_back({line_number, to});
    graph_->constraints.push_back(c);
    return "";
  }

  G2oGraph* graph_;
  std::vector<std::pair<int, int64_t>> pending_ids_;
};

}  // namespace

absl::StatusOr<G2oGraph> ParseG2oGraph(std::string_view text, std::string_view source_name) {
  G2oGraph graph;
  Parser parser(&graph);
  const std::string source(source_name);
  int line_number = 0;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    start = end + 1;
    ++line_number;
    const std::string error = parser.ParseLine(line_number, line);
    if (!error.empty()) {
      return absl::InvalidArgumentError(absl::StrCat(source, ":", line_number, ": ", error));
    }
  }
  const std::string error = parser.CheckIds(&line_number);
  if (!error.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(source, ":", line_number, ": ", error));
  }
  return graph;
}

absl::StatusOr<G2oGraph> ReadG2oGraph(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int error_number = errno;
    return absl::ErrnoToStatus(error_number, absl::StrCat("cannot open pose graph ", path));
  }
  std::ostringstream contents;
  contents << in.rdbuf();
  if (in.bad()) return absl::DataLossError(absl::StrCat("cannot read pose graph ", path));
  return ParseG2oGraph(contents.str(), path);
}

void LoadInto(const G2oGraph& graph, PoseGraphOptimizer* optimizer) {
  for (const Rigid2& p : graph.initial) optimizer->AddNode(p);
  for (const Constraint& c : graph.constraints) optimizer->AddConstraint(c);
  for (NodeId id : graph.fixed) optimizer->SetFixed(id, true);
}

}  // namespace seekmap::pose_graph::testing
