// `deltamush_openmesh parity MESH`: OpenMesh's topology against the library's.
#pragma once

#include <iosfwd>
#include <string>

namespace dmom {

/// Exit codes of the commands.
enum ExitCode : int {
    kExitOk = 0,        ///< parity (every difference explained and checked) / success
    kExitMismatch = 1,  ///< an unexplained difference
    kExitError = 2,     ///< unreadable or empty file, bad arguments, a library error
};

/// Loads `path` with OpenMesh, creates deformers from the same vertices and faces (welding off,
/// then the default welding), compares counts and every neighbour set, and prints what it
/// compared to `out`. Returns kExitOk only on parity.
int run_parity(const std::string& path, std::ostream& out);

}  // namespace dmom
