// Small value-type identifiers (style.md habit 6): things are named by these,
// never by pointers. One template for every id in the project; the tag keeps
// ids of different kinds apart at compile time (a slam::NodeId is not a
// navgraph::NodeId). -1 means "none".
#ifndef SEEKMAP_CORE_COMMON_IDS_H_
#define SEEKMAP_CORE_COMMON_IDS_H_

#include <compare>
#include <cstdint>
#include <utility>

namespace seekmap {

template <typename Tag, typename Value = int32_t>
struct StrongId {
  Value value = -1;

  constexpr StrongId() = default;
  constexpr explicit StrongId(Value v) : value(v) {}
  constexpr bool valid() const { return value >= 0; }
  friend constexpr auto operator<=>(const StrongId&, const StrongId&) = default;
  template <typename H>
  friend H AbslHashValue(H h, const StrongId& id) {
    return H::combine(std::move(h), id.value);
  }
};

}  // namespace seekmap

#endif  // SEEKMAP_CORE_COMMON_IDS_H_
