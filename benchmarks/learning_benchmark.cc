// Cost of learning a gait model end to end (issue 13 targets, one core, CPU time):
// LearnGaitModel with the default GaitLearnOptions (robust contacts, PCA-8, the linear
// model's subspace identification and Ceres refinement, VAR(2) modes, stability,
// VAR baseline, root motion, leave-one-clip-out PCA floor):
//   - BM_Learn/WalkSample: the shipped walks 35_01-35_04 (data/cmu, 1624 frames); target
//     at most 1.0 s;
//   - BM_Learn/NineWalks: the 9 walks of subjects 07 and 35 in ../shared/data/cmu (3407
//     frames), skipped when absent; target at most 3 s;
//   - BM_LearnScaling/N: at least N frames, N = 1e3, 3e3, 1e4, 3e4, 1e5 (once each), made of whole walk clips (the
//     9 walks, or the 4 shipped ones without the shared data) taken in turn and repeated
//     as often as needed, so the number of clips grows with the frames as in a sweep over
//     more trials (the repeated clips are identical data, the problem structure is not);
//     the complexity fit (N = the frames actually used) says how the cost grows.
//   - variants (the walk sample and the 9 walks): 0 the defaults, 1 num_threads = 2,
//     2 analytic Jacobians, 3 analytic compressed, 4 compressed on 2 threads; CPU time is the process's (all
//     threads), so variant 1 gains in wall time only.
// Counters: clips, frames, s_per_1000_frames (CPU seconds per 1000 frames), s_STAGE (CPU
// seconds of each stage per learning, GaitLearnSummary::stage_seconds: segmentation, pca,
// linear_model, switching_modes, stability, var_baseline, pca_floor, full_var,
// phase_template, phase_blend, root_motion; they add up to the total) and peak_heap_MB:
// the largest number of heap bytes in use during one learning run above the bytes in use
// when it started, counted by wrapping glibc's malloc family in this program (every
// allocation of Eigen, Ceres and the library, whatever the allocator above malloc).
//
//   build/bin/learning_benchmark --benchmark_filter=WalkSample
#include <malloc.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <glog/logging.h>

#include "slds/gait/gait_data.h"
#include "slds/gait/gait_model.h"
#include "slds/gait/gait_pipeline.h"

// Heap accounting: glibc's own entry points do the work, these wrappers count the usable
// size of every block (what malloc_usable_size reports, so frees match allocations).
extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t count, size_t size);
void* __libc_realloc(void* pointer, size_t size);
void* __libc_memalign(size_t alignment, size_t size);
void __libc_free(void* pointer);
}

namespace {

std::atomic<int64_t> heap_in_use{0};
std::atomic<int64_t> heap_peak{0};

void CountAllocation(void* pointer) {
  if (pointer == nullptr) return;
  const int64_t now =
      heap_in_use.fetch_add(static_cast<int64_t>(malloc_usable_size(pointer))) +
      static_cast<int64_t>(malloc_usable_size(pointer));
  int64_t peak = heap_peak.load(std::memory_order_relaxed);
  while (now > peak && !heap_peak.compare_exchange_weak(peak, now)) {
  }
}

void CountFree(void* pointer) {
  if (pointer != nullptr) heap_in_use.fetch_sub(static_cast<int64_t>(malloc_usable_size(pointer)));
}

}  // namespace

extern "C" {
void* malloc(size_t size) {
  void* pointer = __libc_malloc(size);
  CountAllocation(pointer);
  return pointer;
}
void* calloc(size_t count, size_t size) {
  void* pointer = __libc_calloc(count, size);
  CountAllocation(pointer);
  return pointer;
}
void* realloc(void* old, size_t size) {
  CountFree(old);
  void* pointer = __libc_realloc(old, size);
  // On failure the old block is still allocated.
  CountAllocation(pointer != nullptr || size == 0 ? pointer : old);
  return pointer;
}
void free(void* pointer) {
  CountFree(pointer);
  __libc_free(pointer);
}
void* memalign(size_t alignment, size_t size) {
  void* pointer = __libc_memalign(alignment, size);
  CountAllocation(pointer);
  return pointer;
}
void* aligned_alloc(size_t alignment, size_t size) { return memalign(alignment, size); }
int posix_memalign(void** result, size_t alignment, size_t size) {
  void* pointer = memalign(alignment, size);
  if (pointer == nullptr) return 12;  // ENOMEM
  *result = pointer;
  return 0;
}
}

namespace slds {
namespace {

const std::string kSample = std::string(SLDS_SOURCE_DIR) + "/data/cmu";
const std::string kShared = std::string(SLDS_SOURCE_DIR) + "/../shared/data/cmu";

// The clips, loaded once per list (empty when a file is missing).
std::vector<GaitClip> LoadWalks(const std::string& dir, const std::vector<const char*>& names) {
  std::string inputs;
  for (const char* name : names) {
    const std::string path = dir + "/" + name + ".amc";
    if (!std::ifstream(path).good()) return {};
    inputs += (inputs.empty() ? "" : ",") + path;
  }
  std::vector<ClipSpec> specs;
  std::vector<GaitClip> clips;
  CHECK(ResolveClipSpecs(inputs, "", "", &specs).ok());
  const Status status = LoadGaitClips(specs, &clips);
  CHECK(status.ok()) << status.message();
  return clips;
}

const std::vector<GaitClip>& WalkSample() {
  static const auto* clips =
      new std::vector<GaitClip>(LoadWalks(kSample, {"35_01", "35_02", "35_03", "35_04"}));
  return *clips;
}

const std::vector<GaitClip>& NineWalks() {
  static const auto* clips = new std::vector<GaitClip>(LoadWalks(
      kShared, {"07_01", "07_02", "07_05", "07_09", "07_11", "35_01", "35_02", "35_03", "35_04"}));
  return *clips;
}

int Frames(const std::vector<GaitClip>& clips) {
  int frames = 0;
  for (const GaitClip& clip : clips) frames += clip.num_frames();
  return frames;
}

// Learns from clips in every iteration; sets the counters.
void Learn(benchmark::State& state, const std::vector<GaitClip>& clips,
           const GaitLearnOptions& options) {
  int64_t peak = 0;
  std::map<std::string, double> stage_seconds;
  for (auto _ : state) {
    const int64_t before = heap_in_use.load();
    heap_peak.store(before);
    GaitModel model;
    GaitLearnSummary summary;
    const Status status = LearnGaitModel(clips, options, &model, &summary);
    CHECK(status.ok()) << status.message();
    for (const auto& stage : summary.stage_seconds) stage_seconds[stage.first] += stage.second;
    benchmark::DoNotOptimize(model.linear.A.data());
    peak = std::max(peak, heap_peak.load() - before);
  }
  const double frames = Frames(clips);
  state.counters["clips"] = static_cast<double>(clips.size());
  state.counters["frames"] = frames;
  state.counters["s_per_1000_frames"] = benchmark::Counter(
      frames / 1000.0, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["peak_heap_MB"] = static_cast<double>(peak) / (1024.0 * 1024.0);
  state.counters["heap_bytes_per_frame"] = static_cast<double>(peak) / frames;
  for (const auto& stage : stage_seconds) {
    state.counters["s_" + stage.first] = benchmark::Counter(stage.second, benchmark::Counter::kAvgIterations);
  }
  state.SetComplexityN(static_cast<int64_t>(frames));
}

// Arg 0: default options; 1: 2 threads; 2: analytic Jacobians; 3: compressed; 4:
// compressed on 2 threads.
GaitLearnOptions Variant(int variant) {
  GaitLearnOptions options;
  if (variant == 1 || variant == 4) options.num_threads = 2;
  if (variant == 2) options.jacobian = JacobianMethod::kAnalytic;
  if (variant >= 3) options.jacobian = JacobianMethod::kAnalyticCompressed;
  return options;
}

// One of the clip lists above, with the options of variant state.range(0).
void BM_Learn(benchmark::State& state, const std::vector<GaitClip>& (*clips)(), const char* missing) {
  if (clips().empty()) {
    state.SkipWithError(missing);
    return;
  }
  Learn(state, clips(), Variant(static_cast<int>(state.range(0))));
}
void Variants(benchmark::internal::Benchmark* benchmark) {
  benchmark->ArgName("variant")->DenseRange(0, 4)->MeasureProcessCPUTime()->Unit(
      benchmark::kMillisecond);
}
BENCHMARK_CAPTURE(BM_Learn, WalkSample, &WalkSample, "data/cmu/35_01-35_04 missing")
    ->Apply(Variants);
BENCHMARK_CAPTURE(BM_Learn, NineWalks, &NineWalks,
                  "../shared/data/cmu (the 9 walks of 07 and 35) missing")
    ->Apply(Variants);

void BM_LearnScaling(benchmark::State& state) {
  const std::vector<GaitClip>& pool = NineWalks().empty() ? WalkSample() : NineWalks();
  if (pool.empty()) {
    state.SkipWithError("no walk clips (data/cmu and ../shared/data/cmu missing)");
    return;
  }
  std::vector<GaitClip> clips;
  for (size_t c = 0; Frames(clips) < state.range(0); ++c) clips.push_back(pool[c % pool.size()]);
  Learn(state, clips, GaitLearnOptions());
}
BENCHMARK(BM_LearnScaling)
    ->Arg(1000)
    ->Arg(3000)
    ->Arg(10000)
    ->Arg(30000)
    ->Arg(100000)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Complexity(benchmark::oN);

}  // namespace
}  // namespace slds

BENCHMARK_MAIN();
