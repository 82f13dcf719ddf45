// Physics step and reset costs of the UMV on ODE (the project's engine) and on MuJoCo (an
// equivalent MJCF generated from the same built robot by UmvToMjcf). Cases pair up by name:
// BM_UmvStep_{ODE,MuJoCo} and BM_UmvReset_{ODE,MuJoCo}; BM_UmvStepWorlds_ODE gives the
// 1- and 2-thread throughput of independent worlds. benchmarks/physics_ratio.sh reads the
// JSON output and prints the ratios.
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <cstdint>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <vector>

#include "umv_mjcf.h"
#include "umv_model/umv.h"

namespace {

constexpr double kSpeed = 1.5;          // forward speed at the start [m/s]
constexpr int kStepsPerRestore = 1000;  // without a controller the bike may fall: start over
constexpr int kWorldsPerThread = 8;     // BM_UmvStepWorlds_ODE

// a UMV rolling at kSpeed on the nominal action, roll free
std::unique_ptr<umv::UmvSim> MakeRollingSim() {
  auto sim = std::make_unique<umv::UmvSim>(umv::UmvParams{});
  umv::InitialState init;
  init.speed = kSpeed;
  sim->Reset(init);
  sim->SetAction(sim->NominalAction(kSpeed / sim->params().geometry.wheel_radius));
  return sim;
}

// the MuJoCo twin of MakeRollingSim, with the state a light reset returns to
struct MjRig {
  umv_bench::MjModelPtr model;
  umv_bench::MjDataPtr data;
  std::vector<mjtNum> qpos0, qvel0;
};

MjRig MakeRollingMj() {
  const umv::UmvSim sim(umv::UmvParams{});
  const double wheel_rate = kSpeed / sim.params().geometry.wheel_radius;
  MjRig rig;
  rig.model = umv_bench::LoadMjcfString(umv_bench::UmvToMjcf(sim));
  const mjModel* m = rig.model.get();
  rig.data.reset(mj_makeData(m));
  mjData* d = rig.data.get();
  if (m->nu != umv::kNumActuators) throw std::runtime_error("MJCF: wrong actuator count");

  // free-joint linear velocity is in world axes: forward is +x; wheels roll without slip
  auto dof = [&](const char* joint) {
    const int id = mj_name2id(m, mjOBJ_JOINT, joint);
    if (id < 0) throw std::runtime_error(std::string("MJCF: no joint ") + joint);
    return m->jnt_dofadr[id];
  };
  d->qvel[dof(umv_bench::kMjcfRootJoint)] = kSpeed;
  d->qvel[dof(umv_bench::kMjcfHinges[umv::kRearWheel])] = wheel_rate;
  d->qvel[dof(umv_bench::kMjcfHinges[umv_bench::kMjcfFrontWheelHinge])] = wheel_rate;
  const umv::Action action = sim.NominalAction(wheel_rate);
  for (int i = 0; i < umv::kNumActuators; ++i) d->ctrl[i] = action[static_cast<std::size_t>(i)];
  mj_forward(m, d);

  rig.qpos0.assign(d->qpos, d->qpos + m->nq);
  rig.qvel0.assign(d->qvel, d->qvel + m->nv);
  return rig;
}

// restores positions and velocities and clears what would carry over; mj_step runs the
// forward pass itself, so the step loop needs no mj_forward after this
void LightReset(MjRig& rig) {
  const mjModel* m = rig.model.get();
  mjData* d = rig.data.get();
  std::memcpy(d->qpos, rig.qpos0.data(), sizeof(mjtNum) * rig.qpos0.size());
  std::memcpy(d->qvel, rig.qvel0.data(), sizeof(mjtNum) * rig.qvel0.size());
  if (m->na > 0) std::memset(d->act, 0, sizeof(mjtNum) * static_cast<std::size_t>(m->na));
  std::memset(d->qacc_warmstart, 0, sizeof(mjtNum) * static_cast<std::size_t>(m->nv));
  d->time = 0.0;
}

int MjWarnings(const mjData* d) {
  int n = 0;
  for (int i = 0; i < mjNWARNING; ++i) n += d->warning[i].number;
  return n;
}

// steps/s in items_per_second and the inverse as us_per_step
void SetStepCounters(benchmark::State& state, std::int64_t steps, std::int64_t restores) {
  state.SetItemsProcessed(steps);
  state.counters["us_per_step"] = benchmark::Counter(
      static_cast<double>(steps) * 1e-6, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["restores"] = static_cast<double>(restores);
}

void BM_UmvStep_ODE(benchmark::State& state) {
  auto sim = MakeRollingSim();
  const umv::UmvState start = sim->Snapshot();
  std::int64_t restores = 0;
  int since_restore = 0;
  for (auto _ : state) {
    if (sim->PhysicsStep() != engine::StepStatus::kOk) {
      state.SkipWithError("ODE step blew up");
      break;
    }
    if (++since_restore == kStepsPerRestore) {
      sim->Restore(start);
      since_restore = 0;
      ++restores;
    }
  }
  SetStepCounters(state, state.iterations(), restores);
}
BENCHMARK(BM_UmvStep_ODE);

void BM_UmvStep_MuJoCo(benchmark::State& state) {
  MjRig rig = MakeRollingMj();
  const mjModel* m = rig.model.get();
  mjData* d = rig.data.get();
  std::int64_t restores = 0, contacts = 0;
  int since_restore = 0;
  for (auto _ : state) {
    mj_step(m, d);
    contacts += d->ncon;
    if (++since_restore == kStepsPerRestore) {
      LightReset(rig);
      since_restore = 0;
      ++restores;
    }
  }
  SetStepCounters(state, state.iterations(), restores);
  // mean contacts per step, and MuJoCo's warnings (a bad acceleration resets the data)
  state.counters["contacts"] =
      benchmark::Counter(static_cast<double>(contacts), benchmark::Counter::kAvgIterations);
  state.counters["warnings"] = MjWarnings(d);
}
BENCHMARK(BM_UmvStep_MuJoCo);

void BM_UmvReset_ODE(benchmark::State& state) {
  auto sim = MakeRollingSim();
  const umv::UmvState start = sim->Snapshot();
  for (int i = 0; i < 100; ++i) (void)sim->PhysicsStep();
  for (auto _ : state) {
    sim->Restore(start);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_UmvReset_ODE);

void BM_UmvReset_MuJoCo(benchmark::State& state) {
  MjRig rig = MakeRollingMj();
  for (int i = 0; i < 100; ++i) mj_step(rig.model.get(), rig.data.get());
  for (auto _ : state) {
    LightReset(rig);
    mj_forward(rig.model.get(), rig.data.get());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_UmvReset_MuJoCo);

// each benchmark thread builds and steps its own worlds; items = physics steps of all
void BM_UmvStepWorlds_ODE(benchmark::State& state) {
  std::vector<std::unique_ptr<umv::UmvSim>> sims;
  std::vector<umv::UmvState> starts;
  for (int i = 0; i < kWorldsPerThread; ++i) {
    sims.push_back(MakeRollingSim());
    starts.push_back(sims.back()->Snapshot());
  }
  std::int64_t restores = 0;
  int since_restore = 0;
  bool ok = true;
  for (auto _ : state) {
    for (auto& sim : sims) ok &= sim->PhysicsStep() == engine::StepStatus::kOk;
    if (!ok) {
      state.SkipWithError("ODE step blew up");
      break;
    }
    if (++since_restore == kStepsPerRestore) {
      for (std::size_t i = 0; i < sims.size(); ++i) sims[i]->Restore(starts[i]);
      since_restore = 0;
      restores += kWorldsPerThread;
    }
  }
  state.SetItemsProcessed(state.iterations() * kWorldsPerThread);
  state.counters["restores"] = static_cast<double>(restores);
}
BENCHMARK(BM_UmvStepWorlds_ODE)->Threads(1)->Threads(2)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
