// A controller's loop around a generated model: the PUMA560 planner of section 4
// (diagrams/puma560_rmp.tdl), as `terminus generate` writes it, planning the joint velocities
// at 10 kHz (its step, 1e-4 s) from the joint angles the robot starts at. Nothing in the loop
// allocates or throws; a fault is a status that names the block.
//   terminus generate diagrams/puma560_rmp.tdl --out model --name puma560
//   cmake -S examples/generated_controller -B build -DMODEL_DIR=$PWD/model && cmake --build build
//   build/controller
#include "puma560.hpp"

#include <cstdio>

int main() {
  static puma560_model planner;  // it holds every buffer: static, or on the heap, not on a small stack
  puma560_params start = puma560_default_params();
  start.theta << 0, -0.9, 0, 1.5, -0.7, 0;  // the joint angles the encoders read (here the diagram's theta0)
  if (puma560_initialize(planner, start) != 0) {
    std::fprintf(stderr, "%s: %s\n", planner.fault_block, planner.fault_message);
    return 1;
  }
  const Eigen::Matrix<double, 6, 1> theta_star(0, -M_PI / 4, 0, M_PI / 2, -M_PI / 4, 0);  // where the joints must return
  double worst = 0;  // the largest tracking error once the tool is on the path, from 2 s on (the paper's figure 8)
  for (int tick = 1; tick <= 60000; ++tick) {  // one period of the path, 6 s
    if (puma560_step(planner) != 0) {
      std::fprintf(stderr, "t = %g: %s: %s\n", planner.fault_time, planner.fault_block, planner.fault_message);
      return 1;
    }
    // planner.dtheta goes to the joint servos here.
    if (planner.time >= 2) worst = std::max(worst, planner.position_error.cwiseAbs().maxCoeff());
  }
  puma560_terminate(planner);
  const double drift = (planner.theta - theta_star).cwiseAbs().maxCoeff();
  std::printf("t = %g s: largest position error from 2 s on %.3g m; |theta(6) - theta*| = %.3g rad\n", planner.time, worst, drift);
  return worst <= 1e-7 && drift <= 3.4e-6 ? 0 : 1;  // as the engine's run meets them (tests/diagrams/paper_part2_test.cpp)
}
