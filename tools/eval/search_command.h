// `seekmap-eval search`: the object search in the simulator, where the truth
// is known (issue 18's measurement). Per configuration, seeded placements of
// four taught KO8 objects and four untaught ones (distractors) on the
// furniture of the built-in flat; the objects are taught from two pictures
// of the simulated camera; after the coverage tour the search looks for the
// taught objects in every room, cold. Prints one line per object and
// configuration and, per strategy run, one summary line (the contract in
// docs/search.md).
#ifndef SEEKMAP_TOOLS_EVAL_SEARCH_COMMAND_H_
#define SEEKMAP_TOOLS_EVAL_SEARCH_COMMAND_H_

#include <string>

namespace seekmap::eval {

std::string SearchUsage();
int RunSearch(int argc, char** argv);

}  // namespace seekmap::eval

#endif  // SEEKMAP_TOOLS_EVAL_SEARCH_COMMAND_H_
