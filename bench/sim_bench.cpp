// Simulator and import benchmarks on the Sweet Home 3D homes.
//   build/bench/sim_bench                      (all)
//   build/bench/sim_bench --benchmark_filter=Render
// Render: one 170x300 RGB-D-instance frame of Studio from each stored camera in turn, at 1 and 2
// OpenMP threads (ms per frame). Import: each example home, jar already open (ms per import).
// Detect: the oracle detector (realistic noise preset) and the object-memory update of eq. 4–5
// on the frames of Studio's stored cameras, the work of one detection update in an episode (ms).
// Segments: the segments detector on the same frames, one core (ms per frame).

#include <benchmark/benchmark.h>

#include <filesystem>
#include <iostream>

#include "occamview/objects/detector.h"
#include "occamview/objects/object_memory.h"
#include "occamview/objects/segments_detector.h"
#include "occamview/scene/sh3d_importer.h"
#include "occamview/sim/simulator.h"

using namespace occamview;

namespace {

Sh3dLibrary* library() {
  static std::unique_ptr<Sh3dLibrary> lib = [] {
    const std::string jar = Sh3dLibrary::defaultJarPath();
    if (!std::filesystem::exists(jar)) {
      std::cerr << "sim_bench: Sweet Home 3D jar absent at " << jar << " (run scripts/setup)\n";
      std::exit(1);
    }
    return std::make_unique<Sh3dLibrary>(jar);
  }();
  return lib.get();
}

const Scene& studio() {
  static const Scene s = library()->importHome("Studio");
  return s;
}

void BM_RenderStudio(benchmark::State& state) {
  SimulatorConfig cfg;
  cfg.num_threads = static_cast<int>(state.range(0));
  Simulator sim(studio(), cfg);
  const auto& cams = studio().cameras;
  std::size_t k = 0;
  for (auto _ : state) {
    Frame f = sim.render(cams[k++ % cams.size()].T_W_C);
    benchmark::DoNotOptimize(f.depth.data());
  }
  state.counters["rays/s"] = benchmark::Counter(static_cast<double>(state.iterations()) * cfg.camera.width * cfg.camera.height,
                                                benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderStudio)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

void BM_DetectAndRememberStudio(benchmark::State& state) {
  Simulator sim(studio(), SimulatorConfig{});
  std::vector<Frame> frames;
  for (const auto& c : studio().cameras) frames.push_back(sim.render(c.T_W_C));
  std::vector<std::string> classes;
  std::vector<std::uint8_t> structural;
  for (const auto& o : studio().objects) {
    classes.push_back(o.class_name);
    structural.push_back(o.structural ? 1 : 0);
  }
  OracleDetector det(classes, structural, OracleDetectorConfig::realistic());
  ObjectMemory memory;
  std::size_t k = 0, detections = 0;
  for (auto _ : state) {
    if (k % frames.size() == 0) memory = ObjectMemory();  // one pass over the cameras, like one episode's memory
    const Frame& f = frames[k % frames.size()];
    const auto d = det.detect(f, static_cast<int>(k++));
    detections += d.size();
    benchmark::DoNotOptimize(memory.update(d, f));
  }
  state.counters["detections"] = static_cast<double>(detections) / static_cast<double>(state.iterations());
  state.counters["objects"] = static_cast<double>(memory.objects().size());
}
BENCHMARK(BM_DetectAndRememberStudio)->Unit(benchmark::kMillisecond)->MinTime(1.0);

void BM_SegmentsStudio(benchmark::State& state) {
  Simulator sim(studio(), SimulatorConfig{});
  std::vector<Frame> frames;
  for (const auto& c : studio().cameras) frames.push_back(sim.render(c.T_W_C));
  SegmentsDetector det;
  std::size_t k = 0, detections = 0;
  for (auto _ : state) {
    const auto d = det.detect(frames[k % frames.size()], static_cast<int>(k));
    ++k;
    detections += d.size();
    benchmark::DoNotOptimize(d.data());
  }
  state.counters["detections"] = static_cast<double>(detections) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_SegmentsStudio)->Unit(benchmark::kMillisecond)->MinTime(1.0);

// Cold: open the jar, read the catalogue and material table, parse every model the home uses.
void BM_ImportHomeCold(benchmark::State& state, const std::string& home) {
  const std::string jar = library()->jarPath();
  for (auto _ : state) {
    Sh3dLibrary lib(jar);
    Scene s = lib.importHome(home);
    benchmark::DoNotOptimize(s.mesh.positions_W.data());
  }
}
// Warm: models already parsed (a sweep that imports many rooms of one library).
void BM_ImportHomeWarm(benchmark::State& state, const std::string& home) {
  library()->importHome(home);
  for (auto _ : state) {
    Scene s = library()->importHome(home);
    benchmark::DoNotOptimize(s.mesh.positions_W.data());
  }
}

const int kRegistered = [] {
  for (const char* h :
       {"Studio", "1BedroomApartmentWithRoundWall", "2BedroomApartment", "2BedroomApartmentWithBowWindow", "3BedroomApartment",
        "2BedroomHouseWithBasement", "3BedroomHouseWithAttic", "3BedroomHouseWithMezzanine", "4BedroomHouse"}) {
    benchmark::RegisterBenchmark((std::string("BM_ImportHomeCold/") + h).c_str(), BM_ImportHomeCold, std::string(h))
        ->Unit(benchmark::kMillisecond)
        ->Iterations(3);
    benchmark::RegisterBenchmark((std::string("BM_ImportHomeWarm/") + h).c_str(), BM_ImportHomeWarm, std::string(h))
        ->Unit(benchmark::kMillisecond)
        ->Iterations(5);
  }
  return 0;
}();

}  // namespace
