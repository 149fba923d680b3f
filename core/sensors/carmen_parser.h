#ifndef SEEKMAP_CORE_SENSORS_CARMEN_PARSER_H_
#define SEEKMAP_CORE_SENSORS_CARMEN_PARSER_H_

#include <optional>
#include <string_view>

#include "absl/status/statusor.h"
#include "core/sensors/sensor_types.h"

namespace seekmap::sensors {

// FLASER lines carry no maximum range. SICK LMS 2xx logs write "no return"
// as 81.83 (intel.clf) or 81.91; ROBOTLASER1 lines of the same scanners state
// 81.9. FLASER scans therefore get this value. Caution: logs clip no-return
// readings to values slightly below (81.83) or far below (aces.clf: 50.00)
// it, so consumers must treat readings at or NEAR max_range_m as no return
// and apply their own usable-range limit.
inline constexpr double kFlaserMaxRangeM = 81.9;

// Parses one line of a CARMEN log (.clf / .log; Kuemmerle et al. 2009
// format, see /work/shared/docs/datasets.md section 2). Pure: no I/O, no
// state; safe to call from any thread.
//
// `line` is one line with or without its trailing "\n" / "\r\n". Tokens are
// separated by any run of ASCII whitespace.
//
// Returns:
//  - an OdometryReading for ODOM;
//  - a LaserScan for FLASER, RAWLASER1..4 and ROBOTLASER1/2. FLASER and
//    ROBOTLASERk scans have has_poses = true (laser pose and robot odometry
//    pose); RAWLASERk scans have none. RAWLASERk / ROBOTLASERk take
//    angle_min_rad = start_angle, angle_increment_rad = angular_resolution
//    and max_range_m from their fields; the remission count must be 0 or
//    equal to the number of range readings.
//    FLASER (no angle fields): angle_min_rad = -pi/2 and, for n readings,
//    angle_increment_rad = pi/n for even n, pi/(n-1) for odd n >= 3, 0 for
//    n <= 1. So 180 and 181 beams give 1 deg steps, 360 and 361 give 0.5 deg
//    (the logs' convention); other counts spread n or n-1 steps over 180 deg.
//    max_range_m = kFlaserMaxRangeM.
//    timestamp_s / timestamp_text are the ipc_timestamp (third-from-last
//    token) parsed / verbatim.
//  - std::nullopt for blank lines, comments ("#" first) and any other
//    message name matching [A-Z][A-Z0-9_-]* (PARAM, SYNC, TRUEPOS,
//    NMEA-GGA, RLASER, ...): known or future messages this parser does not
//    use.
//  - InvalidArgumentError for a malformed line: first token not a message
//    name, too few or too many tokens for the counts the line states, a
//    count that is negative or not an integer, a field that is not a finite
//    number (NaN and infinities are rejected), a range or remission outside
//    float range. The message names the message type, the token index
//    (0 = the message name, so "ODOM: token 3" is theta) with the field name
//    and the offending token, e.g. "ODOM: token 3 (theta) 'abc' is not a
//    number". It carries no file or line: the caller prefixes "FILE:LINE: ".
//
// Numbers are parsed with std::from_chars (locale independent), so decimal
// and exponent forms ("1e-3", "2.5E+02") and a leading '+' are accepted;
// hexadecimal is not.
absl::StatusOr<std::optional<SensorMessage>> ParseCarmenLine(std::string_view line);

}  // namespace seekmap::sensors

#endif  // SEEKMAP_CORE_SENSORS_CARMEN_PARSER_H_
