// The dcservo program: the command line of src/cli/main.cpp.
#include "command.hpp"

int main(int argc, char** argv) { return dcservo::cli::run_cli(argc, argv); }
