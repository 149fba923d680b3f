// `seekmap-eval rooms-score`: precision/recall of a room segmentation image
// against a ground-truth image (core/rooms/segmentation_metric.h; Bormann et
// al., ICRA 2016), in the IPA or ROSE2 ground-truth convention.
#ifndef SEEKMAP_TOOLS_EVAL_ROOMS_SCORE_COMMAND_H_
#define SEEKMAP_TOOLS_EVAL_ROOMS_SCORE_COMMAND_H_

#include <string>

namespace seekmap::eval {

// The usage text of `seekmap-eval rooms-score`, every option.
std::string RoomsScoreUsage();

// Runs `seekmap-eval rooms-score ARGS...`. argv[0] is the subcommand's name
// ("rooms-score"). The report goes to stdout, diagnostics to stderr. Returns
// 0 the scores were computed; 1 an image is missing, undecodable, of an
// unsupported type, of a different size than the other, or the ground truth
// has no room; 2 usage error.
int RunRoomsScore(int argc, char** argv);

}  // namespace seekmap::eval

#endif  // SEEKMAP_TOOLS_EVAL_ROOMS_SCORE_COMMAND_H_
