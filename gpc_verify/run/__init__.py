"""Running a spec: the simulation of protocol (2) on switching topologies and the one pipeline spec ->
design -> run -> certificate."""
