// engram-eval: closed-loop evaluation of the memory and the decision cycle
// in the simulator (see eval_commands.cpp for each command).
#include <string>

#include "eval_commands.hpp"

using namespace engram::sim_cli;

int main(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "sweep") return run_sweep(argc, argv);
  if (argc >= 2 && std::string(argv[1]) == "separability") return run_separability(argc, argv);
  if (argc >= 2 && std::string(argv[1]) == "view") return run_view(argc, argv);
  return run_one(argc, argv);
}
