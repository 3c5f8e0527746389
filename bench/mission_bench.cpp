// A mission's own computation (perception, fusion, planning; not the simulator's rendering
// or motion) on the paper's scene: the time the mission itself reports, one thread.
#include <benchmark/benchmark.h>

#include "planegrip/io/robot_loader.hpp"
#include "planegrip/io/scene_loader.hpp"
#include "planegrip/mission/mission.hpp"
#include "planegrip/sim/grip_physics.hpp"
#include "planegrip/sim/sim_robot.hpp"

namespace planegrip {
namespace {

// The mission on the paper scene at `slip_scale` times the default slip (more corrections, and
// up to two pre-grip views).
void BM_MissionCompute_PaperScene(benchmark::State& state) {
  const kinematics::RobotModel model = io::LoadRobotModel(std::string(PLANEGRIP_SOURCE_DIR) +
                                                          "/config/robot/planegrip_quadruped.urdf");
  const sensor::PinholeCamera camera =
      sensor::CameraFromFov(224, 171, 60 * M_PI / 180, 45 * M_PI / 180);
  const double k = static_cast<double>(state.range(0));
  const sim::SlipConfig slip = sim::ScaledSlip(sim::SlipConfig{}, k);
  unsigned seed = 1;
  double last = 0.0, views = 0.0;
  for (auto _ : state) {
    sim::Scene scene;
    scene.seed = seed++;
    sim::SimRobot robot(scene, model, camera, sim::TofNoiseConfig{}, slip);
    const mission::MissionReport report =
        mission::RunMission(&robot, model, camera, 0.001, mission::MissionConfig{});
    state.SetIterationTime(report.compute_ms * 1e-3);
    last = report.compute_ms;
    views += static_cast<double>(report.views.size());
  }
  state.counters["last_ms"] = last;
  state.counters["views"] = views / static_cast<double>(state.iterations());
}
// A fixed ten missions (seeds 1-10) per repetition: with manual time, the library would
// otherwise run missions until their 3 ms of computation add up to its minimum time, some
// 170 missions of about a second of simulation each. The argument: the slip's scale.
BENCHMARK(BM_MissionCompute_PaperScene)
    ->Arg(1)
    ->Arg(3)
    ->UseManualTime()
    ->Iterations(10)
    ->Unit(benchmark::kMillisecond);

// The simulator's cost, not the mission's: one grip, lift and 1 m carry by the grip controller
// on the simulated robot (MuJoCo, about 12 s of simulated time at 1 ms steps), from the grip
// planned on the paper box's true faces.
void BM_GripPhysics_PaperBox(benchmark::State& state) {
  const kinematics::RobotModel model = io::LoadRobotModel(std::string(PLANEGRIP_SOURCE_DIR) +
                                                          "/config/robot/planegrip_quadruped.urdf");
  const sim::ObjectSpec box;
  std::vector<planning::GripFace> faces;
  for (const sim::SceneFace& f : sim::ObjectFaces(box, Pose2{})) {
    if (f.name != "top") faces.push_back(io::ToGripFace(f));
  }
  const mission::MissionConfig config;
  const planning::GripPlan plan =
      planning::PlanGrip(faces, sim::ObjectFootprint(box), Pose2{}, model, config.grip);
  const planning::GripMotion motion =
      planning::PlanGripMotion(plan, 0.15, model, config.grip, config.motion);
  bool carried = true;
  for (auto _ : state) {
    sim::Scene scene;
    scene.object = box;
    scene.robot_start = plan.X_WR;
    sim::SimRobot robot(scene, model, sensor::CameraFromFov(224, 171, 1.05, 0.79),
                        sim::TofNoiseConfig{}, sim::SlipConfig{});
    mission::GripController controller(&robot, model, config.controller);
    carried = carried && controller.Run(motion).carried && robot.physics().carried;
  }
  if (!carried) state.SkipWithError("the box was not carried");
}
BENCHMARK(BM_GripPhysics_PaperBox)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace planegrip

BENCHMARK_MAIN();
