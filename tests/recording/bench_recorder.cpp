// MCAP write throughput of 100-byte samples and read rate (issue 5: goal >= 100 MB/s written).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "mcap.h"

namespace {

using namespace foresight::mcap;

std::string bench_path(const char* name) {
  return (std::filesystem::temp_directory_path() / (std::string("foresight_bench_") + std::to_string(getpid()) + name)).string();
}

constexpr int kMessages = 200'000;  // 20 MB of payload per iteration

void write_file(const std::string& path, Compression c, std::vector<uint8_t>& payload) {
  WriterOptions o;
  o.compression = c;
  Writer w(path, o);
  const uint16_t s = w.add_schema("foresight::msg::JointState", "omgidl", "struct JointState {};");
  uint16_t ch[7];
  for (int i = 0; i < 7; ++i) ch[i] = w.add_channel(s, "topic/" + std::to_string(i), "cdr");
  for (int i = 0; i < kMessages; ++i) {
    // Slowly varying payload, like a control-loop sample: a counter and some drifting values.
    payload[0] = static_cast<uint8_t>(i);
    payload[1] = static_cast<uint8_t>(i >> 8);
    payload[20 + (i % 64)] ^= 1;
    const uint64_t t = static_cast<uint64_t>(i / 7) * 1'000'000;  // 7 topics at 1 kHz
    w.write(ch[i % 7], static_cast<uint32_t>(i), t, t, payload.data(), payload.size());
  }
  w.close();
}

void BM_Write100B(benchmark::State& state) {
  const auto c = static_cast<Compression>(state.range(0));
  const std::string path = bench_path("_w.mcap");
  std::vector<uint8_t> payload(100, 0x42);
  for (auto _ : state) write_file(path, c, payload);
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * kMessages * 100);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * kMessages);
  state.SetLabel(compression_name(c)[0] ? compression_name(c) : "none");
  std::filesystem::remove(path);
}
BENCHMARK(BM_Write100B)->Arg(static_cast<int>(Compression::kNone))->Arg(static_cast<int>(Compression::kZstd))
    ->Arg(static_cast<int>(Compression::kLz4))->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Read100B(benchmark::State& state) {
  const auto c = static_cast<Compression>(state.range(0));
  const std::string path = bench_path("_r.mcap");
  std::vector<uint8_t> payload(100, 0x42);
  write_file(path, c, payload);
  for (auto _ : state) {
    uint64_t bytes = 0;
    scan(path, [&](const MessageView& m) { bytes += m.size; });
    benchmark::DoNotOptimize(bytes);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * kMessages * 100);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * kMessages);
  state.SetLabel(compression_name(c)[0] ? compression_name(c) : "none");
  std::filesystem::remove(path);
}
BENCHMARK(BM_Read100B)->Arg(static_cast<int>(Compression::kNone))->Arg(static_cast<int>(Compression::kZstd))
    ->Arg(static_cast<int>(Compression::kLz4))->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
