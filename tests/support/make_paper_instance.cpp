// Writes the paper's Case 2 initial grasp (metric/spec.md section 7; S-points at F2/F4) as an instance
// file: the source of configs/instances/paper_case2_s.yaml.   make_paper_instance OUT.yaml
#include <iostream>

#include "support/paper_hand.h"
#include "tvmmp/error.h"
#include "tvmmp/metric/instance_io.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_paper_instance OUT.yaml\n";
    return 2;
  }
  try {
    tvmmp::SaveInstance(tvmmp::testing::PaperCase2(tvmmp::ContactState::kS), argv[1]);
  } catch (const tvmmp::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
