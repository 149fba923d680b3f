// Small value-type identifiers of the navigation graph: nodes, edges and
// rooms are named by these, never by pointers (style.md habit 6). Ids are
// dense and never reused: node n is graph.nodes()[n.value].
#ifndef SEEKMAP_CORE_NAVGRAPH_IDS_H_
#define SEEKMAP_CORE_NAVGRAPH_IDS_H_

#include "core/common/ids.h"

namespace seekmap::navgraph {

struct NodeIdTag {};
struct EdgeIdTag {};
struct RoomIdTag {};
using NodeId = StrongId<NodeIdTag>;
using EdgeId = StrongId<EdgeIdTag>;
// Room ids start at 1 so that 0 can mean "no room" in label images.
using RoomId = StrongId<RoomIdTag>;

}  // namespace seekmap::navgraph

#endif  // SEEKMAP_CORE_NAVGRAPH_IDS_H_
