#ifndef SEEKMAP_TOOLS_EVAL_LOCALIZE_COMMAND_H_
#define SEEKMAP_TOOLS_EVAL_LOCALIZE_COMMAND_H_

namespace seekmap::eval {

// seekmap-eval localize --state STATE --log FILE --out POSES.txt
// Localisation in a saved map (the daemon's mapping loop in localisation
// mode) over a CARMEN log; see the usage text.
int RunLocalize(int argc, char** argv);

}  // namespace seekmap::eval

#endif  // SEEKMAP_TOOLS_EVAL_LOCALIZE_COMMAND_H_
