#pragma once
// `hardshock sweep`: one shock ensemble per value of a config key, resumable, and the table the
// paper's Hugoniot, Rayleigh-line and D(u_p) figures are drawn from (each point's end state:
// analysis/end_state.hpp).
#include <iosfwd>
#include <string>
#include <vector>

namespace hardshock {

int sweep_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace hardshock
