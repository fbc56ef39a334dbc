// Decode throughput of the real VLP-16 capture: wearmap's pcap -> sweeps stream vs the baseline of
// reading the same records with libpcap alone (pcap_next_ex, no decoding), measured in the same run.
#include <benchmark/benchmark.h>
#include <pcap/pcap.h>

#include <filesystem>

#include "wearmap/io/velodyne.hpp"

namespace {

const std::filesystem::path kPcap = std::filesystem::path(WEARMAP_SHARED_DATA) / "vlp16-indoor-static" / "vlp16-50frames.pcap";

void set_counters(benchmark::State& state, size_t packets) {
  const double bytes = static_cast<double>(std::filesystem::file_size(kPcap));
  state.counters["packets/s"] = benchmark::Counter(static_cast<double>(packets), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["MB/s"] = benchmark::Counter(bytes / 1e6, benchmark::Counter::kIsIterationInvariantRate);
}

// Baseline: libpcap reading every record.
void BM_LibpcapRead(benchmark::State& state) {
  size_t records = 0;
  for (auto _ : state) {
    char err[PCAP_ERRBUF_SIZE];
    pcap_t* p = pcap_open_offline(kPcap.c_str(), err);
    if (!p) {
      state.SkipWithError(err);
      return;
    }
    pcap_pkthdr* h;
    const u_char* d;
    size_t n = 0, sum = 0;
    while (pcap_next_ex(p, &h, &d) == 1) {
      ++n;
      sum += d[h->caplen - 1];  // touch the record
    }
    pcap_close(p);
    benchmark::DoNotOptimize(sum);
    records = n;
  }
  set_counters(state, records);
}

// wearmap: libpcap + UDP parsing + VLP-16 decoding + sweep splitting, every sweep produced.
void BM_Vlp16PcapDecode(benchmark::State& state) {
  size_t packets = 0;
  for (auto _ : state) {
    wearmap::PcapOptions o;
    o.keep_partial = true;
    wearmap::Vlp16PcapStream s(kPcap, o);
    wearmap::Sweep sw;
    size_t points = 0;
    while (s.next(sw)) points += sw.cloud.size();
    benchmark::DoNotOptimize(points);
    packets = s.stats().records;
  }
  set_counters(state, packets);
}

BENCHMARK(BM_LibpcapRead)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Vlp16PcapDecode)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
