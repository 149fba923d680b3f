// Status propagation for functions returning absl::Status or
// absl::StatusOr<T> (bad input, I/O), in every layer:
//
//   SEEKMAP_RETURN_IF_ERROR(expr);          // expr: absl::Status
//   SEEKMAP_ASSIGN_OR_RETURN(auto x, expr); // expr: absl::StatusOr<T>
//
// Programmer errors are CHECKed instead (core/common/check.h).
#ifndef SEEKMAP_CORE_COMMON_STATUS_MACROS_H_
#define SEEKMAP_CORE_COMMON_STATUS_MACROS_H_

#include "absl/status/status.h"
#include "absl/status/statusor.h"

#define SEEKMAP_RETURN_IF_ERROR(expression)        \
  do {                                             \
    ::absl::Status seekmap_status_ = (expression); \
    if (!seekmap_status_.ok()) [[unlikely]] {      \
      return seekmap_status_;                      \
    }                                              \
  } while (false)

#define SEEKMAP_STATUS_CONCAT_INNER_(a, b) a##b
#define SEEKMAP_STATUS_CONCAT_(a, b) SEEKMAP_STATUS_CONCAT_INNER_(a, b)

#define SEEKMAP_ASSIGN_OR_RETURN(lhs, expression)                                          \
  SEEKMAP_ASSIGN_OR_RETURN_IMPL_(SEEKMAP_STATUS_CONCAT_(seekmap_statusor_, __LINE__), lhs, \
                                 expression)

#define SEEKMAP_ASSIGN_OR_RETURN_IMPL_(statusor, lhs, expression) \
  auto statusor = (expression);                                   \
  if (!statusor.ok()) [[unlikely]] {                              \
    return std::move(statusor).status();                          \
  }                                                               \
  lhs = *std::move(statusor)

#endif  // SEEKMAP_CORE_COMMON_STATUS_MACROS_H_
