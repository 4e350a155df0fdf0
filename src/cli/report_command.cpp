#include "cli/report_command.hpp"

#include <filesystem>
#include <ostream>
#include <stdexcept>

#include "analysis/report.hpp"
#include "cli/usage.hpp"
#include "io/atomic_file.hpp"

namespace hardshock {
namespace fs = std::filesystem;

const char* const kReportHelp =
    R"HELP(usage: hardshock report [ROOT] [--out FILE]

Checks the claims of Sirmas & Radulescu (sections III and IV) against the outputs of
paper/run_paper.sh under ROOT (default runs/paper) and writes a Markdown report to FILE
(default paper/REPORT.md; written atomically, clock-free, so the same outputs give the same
file; `hardshock report paper/results` regenerates paper/REPORT.md from the committed reduced
results). Prints the claims table.

Reads (each optional; a claim whose inputs are missing is "not measured (missing: ...)"):
  ROOT/headline/, ROOT/eq_ratio_up*_us*/, ROOT/grid_r*_eps*/   summary.json, fields.h5 (or
                                       reduced.h5, `hardshock reduce`), analysis.json
                                       (`hardshock analyze`), config.toml
  ROOT/hugoniot/, ROOT/velocity/       `hardshock sweep` tables (sweep.csv, point dirs)
  ROOT/cooling/eta*_eps*/summary.json  homogeneous cooling (clustering times)

Table: claim (paper section), the paper's value, ours +- 1 standard error with n, the
criterion, and the verdict agree / disagree / not measured; the decision rules are in the
report's preamble. Exit codes: 0 written, 1 I/O failure, 2 bad input.
)HELP";

int report_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  std::string root, file;
  bool have_root = false, have_out = false;
  try {
    for (std::size_t i = 0; i < args.size(); ++i) {
      std::string a = args[i];
      if (a == "-h" || a == "--help") {
        out << kReportHelp;
        return 0;
      }
      if (a == "--out" || a.rfind("--out=", 0) == 0) {
        if (have_out) throw UsageError("--out given twice");
        have_out = true;
        if (a == "--out") {
          if (i + 1 >= args.size()) throw UsageError("--out needs a file name");
          file = args[++i];
        } else {
          file = a.substr(6);
        }
        if (file.empty()) throw UsageError("--out needs a file name");
        continue;
      }
      if (a.size() > 1 && a[0] == '-')
        throw UsageError("unknown option " + a + " (allowed: --out, --help)");
      if (have_root)
        throw UsageError("report takes one root directory (got " + root + " and " + a + ")");
      root = a;
      have_root = true;
    }
    if (!have_root) root = "runs/paper";
    if (!have_out) file = "paper/REPORT.md";
    std::error_code ec;
    if (!fs::is_directory(root, ec))
      throw UsageError("run root " + root +
                       " is not a directory (the ROOT of paper/run_paper.sh, default runs/paper)");
    if (fs::is_directory(file, ec))
      throw UsageError("--out " + file + " is a directory, expected a file name");
  } catch (const UsageError& e) {
    err << "hardshock report: " << e.what() << "\n";
    return 2;
  }
  try {
    const analysis::Report r = analysis::build_report(root, root);
    const std::string md = analysis::report_markdown(r);
    const fs::path target(file);
    if (target.has_parent_path()) fs::create_directories(target.parent_path());
    io::write_text_atomic(target, md);
    out << analysis::claims_table(r);
    err << "hardshock report: wrote " << file << "\n";
    return 0;
  } catch (const std::exception& e) {
    err << "hardshock report: error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace hardshock
