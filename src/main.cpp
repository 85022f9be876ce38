#include "shoal/cli.hpp"

int main(int argc, char** argv) { return shoal::main_cli(argc, argv); }
