#pragma once
// engram-eval's commands (eval_commands.cpp). Each parses its own arguments
// (argv[first..]) and returns the exit code. Not real-time safe.
namespace engram::sim_cli {

/// engram-eval [options]: one closed-loop evaluation.
int run_one(int argc, char** argv);
/// engram-eval sweep: a grid of runs.
int run_sweep(int argc, char** argv);
/// engram-eval view: the view the robot has at a pose, as a picture (a goal image).
int run_view(int argc, char** argv);
/// engram-eval separability: how far apart the world's views lie in feature space.
int run_separability(int argc, char** argv);

}  // namespace engram::sim_cli
