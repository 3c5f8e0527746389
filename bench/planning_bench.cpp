// Planning speed: the observation planner (Eqs. 1-9 and the view checks) and the grip
// planner on the paper's Section 6.1 (200 poses along f, four IK solutions each, bisection).
#include <benchmark/benchmark.h>

#include "planegrip/io/robot_loader.hpp"
#include "planegrip/io/scene_loader.hpp"
#include "planegrip/planning/grip_planner.hpp"
#include "planegrip/planning/observation_planner.hpp"
#include "planegrip/sim/scene.hpp"

namespace planegrip {
namespace {

void BM_PlanObservations_PaperBox(benchmark::State& state) {
  const sim::FrontExtent front = sim::TrueFrontExtent(sim::ObjectSpec{}, Pose2{});
  const planning::ObjectExtent extent{front.l_W, front.r_W, front.top_z_m, front.bottom_z_m};
  for (auto _ : state) {
    benchmark::DoNotOptimize(planning::PlanObservations(extent, {}));
  }
}
BENCHMARK(BM_PlanObservations_PaperBox)->Unit(benchmark::kMicrosecond);

void BM_PlanGrip_Section61(benchmark::State& state) {
  const kinematics::RobotModel robot = io::LoadRobotModel(std::string(PLANEGRIP_SOURCE_DIR) +
                                                          "/config/robot/planegrip_quadruped.urdf");
  const sim::ObjectSpec box;
  std::vector<planning::GripFace> faces;
  for (const auto& f : sim::ObjectFaces(box, Pose2{})) {
    if (f.name == "front" || f.name == "left" || f.name == "right") {
      faces.push_back(io::ToGripFace(f));
    }
  }
  const std::vector<Eigen::Vector2d> footprint = sim::ObjectFootprint(box);
  const Pose2 q{{0.15473, 0.45027}, -M_PI / 4};
  for (auto _ : state) {
    benchmark::DoNotOptimize(planning::PlanGrip(faces, footprint, q, robot, {}));
  }
}
BENCHMARK(BM_PlanGrip_Section61)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace planegrip

BENCHMARK_MAIN();
