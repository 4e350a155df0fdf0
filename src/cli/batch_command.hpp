#pragma once
// `hardshock batch PLAN`: many runs from one plan file, sharing what they can. Shock runs of one
// trajectory class (scenario/shock.hpp: runs that differ only in where they end and in what they
// observe) make each realization's trajectory once between them, and every run writes the files
// it writes alone (`hardshock run`), byte for byte but for the wall clock.
#include <iosfwd>
#include <string>
#include <vector>

namespace hardshock {

int batch_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
extern const char* const kBatchHelp;

}  // namespace hardshock
