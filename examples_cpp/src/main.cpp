// deltamush_openmesh: drives the deltamush C API from C++ on meshes loaded with OpenMesh.
//
//   deltamush_openmesh parity MESH      compare OpenMesh's topology with the library's
//   deltamush_openmesh deform MESH OUT  bend MESH with a two-bone rig, resolve collisions
#include "deform.hpp"
#include "parity.hpp"

#include <exception>
#include <iostream>
#include <string>

namespace {

int usage() {
    std::cerr << "usage: deltamush_openmesh parity MESH\n"
                 "       deltamush_openmesh deform MESH OUT\n"
                 "MESH/OUT: any format OpenMesh reads/writes (OBJ, OFF, PLY, STL)\n";
    return dmom::kExitError;
}

}  // namespace

int main(int argc, char** argv) {
    const std::string command = argc > 1 ? argv[1] : "";
    try {
        if (command == "parity" && argc == 3) return dmom::run_parity(argv[2], std::cout);
        if (command == "deform" && argc == 4) return dmom::run_deform(argv[2], argv[3], std::cout);
    } catch (const std::exception& e) {
        std::cerr << "deltamush_openmesh " << command << ": error: " << e.what() << '\n';
        return dmom::kExitError;
    }
    return usage();
}
