// decotune: the command-line workbench. All work is done in cli.cpp so tests can run it in
// process.
#include <iostream>

#include "cli.hpp"

int main(int argc, char** argv) { return decotune::cli::run(argc, argv, std::cout, std::cerr); }
