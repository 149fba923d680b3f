// Small value-type identifiers of the navigation graph: nodes, edges and
// rooms are named by these, never by pointers (style.md habit 6). Ids are
// dense and never reused: node n is graph.nodes()[n.value].
#ifndef SEEKMAP_CORE_NAVGRAPH_IDS_H_
#define SEEKMAP_CORE_NAVGRAPH_IDS_H_

#include <compare>
#include <cstdint>
#include <utility>

namespace seekmap::navgraph {

template <typename Tag>
struct StrongId {
  // -1 = invalid / none.
  int32_t value = -1;

  constexpr StrongId() = default;
  constexpr explicit StrongId(int32_t v) : value(v) {}
  constexpr bool valid() const { return value >= 0; }
  friend constexpr auto operator<=>(const StrongId&, const StrongId&) = default;
  template <typename H>
  friend H AbslHashValue(H h, const StrongId& id) {
    return H::combine(std::move(h), id.value);
  }
};

struct NodeIdTag {};
struct EdgeIdTag {};
struct RoomIdTag {};
using NodeId = StrongId<NodeIdTag>;
using EdgeId = StrongId<EdgeIdTag>;
// Room ids start at 1 so that 0 can mean "no room" in label images.
using RoomId = StrongId<RoomIdTag>;

}  // namespace seekmap::navgraph

#endif  // SEEKMAP_CORE_NAVGRAPH_IDS_H_
