// `seekmap-eval relations`: the relations metric of Kuemmerle et al. 2009
// (tools/eval/relations_metric.h) of a poses file against a relations file.
#ifndef SEEKMAP_TOOLS_EVAL_RELATIONS_COMMAND_H_
#define SEEKMAP_TOOLS_EVAL_RELATIONS_COMMAND_H_

#include <string>

namespace seekmap::eval {

// The usage text of `seekmap-eval relations`, every option.
std::string RelationsUsage();

// Runs `seekmap-eval relations ARGS...`. argv[0] is the subcommand's name
// ("relations"). The report goes to stdout, diagnostics to stderr. Returns
// 0 the metric was computed; 1 a file could not be read or parsed, or
// relations had timestamps without a pose (without --allow-missing);
// 2 usage error.
int RunRelations(int argc, char** argv);

}  // namespace seekmap::eval

#endif  // SEEKMAP_TOOLS_EVAL_RELATIONS_COMMAND_H_
