// The main job run by scripts/run_main.sh. Placeholder until the paper reproduction lands.
#include <fdem/fdem.hpp>

#include <iostream>

int main() {
  std::cout << "fdem " << fdem::version() << "\n"
            << "placeholder: the paper reproduction (table1, fig13) replaces this job\n";
  return 0;
}
