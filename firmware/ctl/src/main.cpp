// ivpf-ctl: the operator's client of ivpf-fw's command socket (docs/operate.md).
#include <cstdio>

#include "firmware/ctl/ctl.hpp"

int main(int argc, char** argv) { return firmware::ctl::run_ctl(argc, argv, stdout, stderr, stdin); }
