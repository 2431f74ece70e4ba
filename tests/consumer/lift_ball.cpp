// Plans the paper hand's lift of the ball through the installed tvmmp package and prints the
// result: what a user's pipeline needs, in a few lines.
#include <iostream>

#include "tvmmp/error.h"
#include "tvmmp/geometry/hand.h"
#include "tvmmp/planner/planner.h"

int main() {
  const std::string data = TVMMP_DATA_DIR;
  try {
    const tvmmp::geometry::Hand hand = tvmmp::geometry::LoadHand(data + "/configs/hands/paper_hand.yaml");
    const tvmmp::planner::ObjectModel ball = tvmmp::planner::LoadObject(data + "/configs/objects/ball.yaml");
    const tvmmp::planner::Task lift = tvmmp::planner::LoadTask(data + "/configs/tasks/lift.yaml");
    tvmmp::planner::PlannerOptions options;
    options.search.max_candidates = 200;
    const tvmmp::planner::PlanResult r = tvmmp::planner::PlanGrasp(hand, ball, lift, options);
    if (!r.ok()) {
      std::cout << "no grasp: " << r.reason << "\n";
      return 3;
    }
    std::cout << "tvmmp " << r.tvmmp << " min_tvmmp " << r.min_tvmmp << " contacts " << r.contacts.size() << "\n";
    return 0;
  } catch (const tvmmp::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
}
