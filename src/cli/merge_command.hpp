#pragma once
// `hardshock merge DIR... --out DIR [--overwrite]`: the parts of one ensemble (runs of the same
// config made with --realizations-range, e.g. the tasks of a job array) into the files one run
// of all their realizations writes, for every scenario (scenario/scenarios.hpp).
#include <iosfwd>
#include <string>
#include <vector>

namespace hardshock {

/// args: the words after `hardshock merge`. 0 on success (the summary on out); 2 on bad input
/// (one line on err, nothing written); `--help` prints usage to out and returns 0.
int merge_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace hardshock
