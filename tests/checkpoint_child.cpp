// Child program of test_checkpoint: runs checkpoint_scene's critical-depth search (argv[1] =
// "depth") or strength-reduction search ("fos") with the checkpoint file argv[2] ("-" for none)
// and writes checkpoint_scene::describe() of the result to argv[3]. Prints "resumed" when it
// started from a checkpoint. The test kills it mid-run and runs it again.
#include "checkpoint_scene.hpp"

#include <fstream>
#include <iostream>
#include <string>

int main(int argc, char** argv) {
  const std::string search = argc == 4 ? argv[1] : "";
  if (search != "depth" && search != "fos") {
    std::cerr << "usage: checkpoint_child depth|fos CHECKPOINT|- RESULT\n";
    return 2;
  }
  const std::string ckpt = argv[2] == std::string("-") ? "" : argv[2];
  try {
    if (!ckpt.empty() && std::ifstream(ckpt)) std::cout << "resumed" << std::endl;
    checkpoint_scene::stepper st;
    st.pause = std::chrono::milliseconds(5);
    std::string result;
    if (search == "depth") {
      auto sm = checkpoint_scene::make();
      const auto r = fdem::find_critical_depth(sm, st, checkpoint_scene::options(ckpt));
      result = checkpoint_scene::describe(r, sm);
    } else {
      auto m = checkpoint_scene::incline();
      result = checkpoint_scene::describe(
          fdem::factor_of_safety(m, st, checkpoint_scene::fos_options(ckpt)));
    }
    fdem::io::write_file_atomic(argv[3], result);
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
  return 0;
}
