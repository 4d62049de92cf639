// Child program of test_checkpoint: runs checkpoint_scene's critical-depth search with the
// checkpoint file argv[1] ("-" for none) and writes checkpoint_scene::describe() of the result
// to argv[2]. Prints "resumed at stage N" when it started from a checkpoint. The test kills it
// mid-run and runs it again.
#include "checkpoint_scene.hpp"

#include <fstream>
#include <iostream>
#include <string>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: checkpoint_child CHECKPOINT|- RESULT\n";
    return 2;
  }
  const std::string ckpt = argv[1] == std::string("-") ? "" : argv[1];
  try {
    auto sm = checkpoint_scene::make();
    if (!ckpt.empty() && std::ifstream(ckpt)) std::cout << "resumed" << std::endl;
    checkpoint_scene::stepper st;
    st.pause = std::chrono::milliseconds(5);
    const auto r = fdem::find_critical_depth(sm, st, checkpoint_scene::options(ckpt));
    fdem::io::write_file_atomic(argv[2], checkpoint_scene::describe(r, sm));
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
  return 0;
}
