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

// Every candidate pair of a regular prism's sides (issue 15: at most 2 ms for 16 sides): its
// N upright faces, N (N - 1) / 2 pairs tried by the friction cones, the parallel and opposed
// ones sampled.
void BM_PlanGrip_Prism(benchmark::State& state) {
  const kinematics::RobotModel robot = io::LoadRobotModel(std::string(PLANEGRIP_SOURCE_DIR) +
                                                          "/config/robot/planegrip_quadruped.urdf");
  sim::ObjectSpec prism;
  prism.shape = sim::ObjectShape::kPrism;
  prism.sides = static_cast<int>(state.range(0));
  prism.circumradius_m = 0.13;
  prism.height_m = 0.15;
  prism.X_WO.position_m = {0.60, 0.0};
  std::vector<planning::GripFace> faces;
  for (const auto& f : sim::ObjectFaces(prism, Pose2{})) {
    if (f.name != "top") faces.push_back(io::ToGripFace(f));
  }
  const std::vector<Eigen::Vector2d> footprint = sim::ObjectFootprint(prism);
  // Arg 1: the mission's way (poses in score order until none can win); 0: every pose of
  // every pair evaluated (plan-grip's, for the candidates' figure). The same plan either way.
  planning::GripPlannerConfig config;
  config.evaluate_all = state.range(1) == 0;
  int pairs = 0, poses = 0;
  for (auto _ : state) {
    const planning::GripPlan plan = planning::PlanGrip(faces, footprint, Pose2{}, robot, config);
    pairs = static_cast<int>(plan.pairs.size());
    poses = static_cast<int>(plan.candidates.size());
    benchmark::DoNotOptimize(plan);
  }
  state.counters["faces"] = static_cast<double>(faces.size());
  state.counters["pairs"] = pairs;
  state.counters["poses_evaluated"] = poses;
}
BENCHMARK(BM_PlanGrip_Prism)
    ->ArgNames({"sides", "by_score"})
    ->Args({8, 1})
    ->Args({16, 1})
    ->Args({8, 0})
    ->Args({16, 0})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace planegrip

BENCHMARK_MAIN();
