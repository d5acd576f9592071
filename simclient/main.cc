// uavcr-sim: the simulated-traffic client (load tests, closed-loop flights through the
// service, scenario files). See simclient/commands.h.
#include <iostream>

#include "simclient/commands.h"

int main(int argc, char** argv) { return uavcr::sim::SimMain(argc, argv, std::cout, std::cerr); }
