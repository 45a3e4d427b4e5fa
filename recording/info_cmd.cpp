// `foresight info FILE`: what a recording holds, like `ros2 bag info`: topics, types, counts, rates,
// duration, lost samples, whether it is complete (and if not, which chunks, how many messages and
// what log time a damaged or truncated file lost, or a recovered one lost before it was
// rewritten), and the configuration it carries.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <map>

#include "mcap.h"
#include "recording.h"
#include "recording/commands.h"

namespace foresight::cmd {

namespace {

std::string human_bytes(uintmax_t n) {
  char b[64];
  if (n >= (1u << 20)) std::snprintf(b, sizeof b, "%.1f MiB", static_cast<double>(n) / (1 << 20));
  else if (n >= 1024) std::snprintf(b, sizeof b, "%.1f KiB", static_cast<double>(n) / 1024);
  else std::snprintf(b, sizeof b, "%ju B", n);
  return b;
}

struct TopicStats {
  uint64_t count = 0, lost = 0, first_t = 0, last_t = 0, last_seq = 0;
  bool any = false;
};

}  // namespace

int info(int argc, char** argv) {
  CLI::App app{"Show what a recording holds: topics, counts, rates, duration, lost samples, configuration."};
  std::string file, show;
  bool json = false;
  app.add_option("file", file, "MCAP recording")->required();
  app.add_option("--config-text", show, "print the stored configuration file KEY (e.g. controller) and exit");
  app.add_flag("--json", json, "print the summary as JSON");
  CLI11_PARSE(app, argc, argv);

  std::map<uint16_t, TopicStats> st;
  const mcap::ScanResult r = mcap::scan(file, [&](const mcap::MessageView& m) {
    TopicStats& s = st[m.channel_id];
    // The MCAP sequence field carries the sample's seq (the step in lockstep).
    if (s.any && m.sequence > s.last_seq + 1) s.lost += m.sequence - s.last_seq - 1;
    if (!s.any || m.sequence > s.last_seq) s.last_seq = m.sequence;
    if (!s.any || m.log_time_ns < s.first_t) s.first_t = m.log_time_ns;
    if (!s.any || m.log_time_ns > s.last_t) s.last_t = m.log_time_ns;
    s.any = true;
    ++s.count;
  });
  std::map<std::string, std::string> config, version, lost, recovery;
  for (const auto& md : r.metadata) {
    if (md.name == mcap::kRecoveryMetadata)
      for (const auto& [k, v] : md.entries) recovery[k] = v;
    auto& dst = md.name == rec::kConfigMetadata ? config : md.name == rec::kVersionMetadata ? version : lost;
    if (md.name != rec::kConfigMetadata && md.name != rec::kVersionMetadata && md.name != rec::kLostMetadata) continue;
    for (const auto& [k, v] : md.entries) dst[k] = v;
  }
  if (!show.empty()) {
    auto it = config.find(show);
    if (it == config.end()) {
      std::fprintf(stderr, "foresight info: %s stores no configuration '%s' (it has:", file.c_str(), show.c_str());
      for (const auto& [k, v] : config) std::fprintf(stderr, " %s", k.c_str());
      std::fprintf(stderr, ")\n");
      return 1;
    }
    std::fputs(it->second.c_str(), stdout);
    return 0;
  }
  const double duration_s = r.message_count ? static_cast<double>(r.message_end_time - r.message_start_time) * 1e-9 : 0.0;
  const uintmax_t size = std::filesystem::file_size(file);
  nlohmann::json j;
  j["file"] = file;
  j["size_bytes"] = size;
  j["library"] = r.library;
  // Complete: closed properly, nothing skipped, and not rewritten from a file that lost data.
  const bool complete = r.intact() && recovery.empty();
  j["complete"] = complete;
  j["has_footer"] = r.has_footer;
  j["data_crc_mismatch"] = r.data_crc_mismatch;
  j["stop_reason"] = r.stop_reason;
  j["chunks"] = r.chunk_count;
  j["damaged"] = nlohmann::json::array();
  for (const auto& d : r.damage) {
    nlohmann::json dj;
    dj["offset"] = d.offset;
    dj["length_bytes"] = d.length;
    dj["reason"] = d.reason;
    dj["indexed"] = d.indexed;
    dj["chunks"] = d.chunks;
    if (d.indexed) dj["messages"] = d.messages;
    dj["start_s"] = static_cast<double>(d.start_time_ns) * 1e-9;
    dj["end_s"] = static_cast<double>(d.end_time_ns) * 1e-9;
    dj["text"] = mcap::describe(d, r);
    j["damaged"].push_back(dj);
  }
  j["lost_chunks"] = r.lost_chunks();
  if (r.has_summary) j["lost_messages"] = r.lost_messages();
  if (!recovery.empty()) j["recovery"] = recovery;
  j["messages"] = r.message_count;
  j["start_s"] = static_cast<double>(r.message_start_time) * 1e-9;
  j["end_s"] = static_cast<double>(r.message_end_time) * 1e-9;
  j["duration_s"] = duration_s;
  uint64_t lost_total = 0;
  for (const auto& [id, ch] : r.channels) {
    const TopicStats& s = st[id];
    const rec::TopicInfo* ti = rec::find_topic(ch.topic);
    const bool step = ti && ti->step_stream;
    const double span = static_cast<double>(s.last_t - s.first_t) * 1e-9;
    nlohmann::json t;
    t["topic"] = ch.topic;
    auto sc = r.schemas.find(ch.schema_id);
    t["type"] = sc == r.schemas.end() ? "" : sc->second.name;
    t["encoding"] = ch.message_encoding;
    t["count"] = s.count;
    t["rate_hz"] = s.count > 1 && span > 0 ? static_cast<double>(s.count - 1) / span : 0.0;
    if (step) {
      t["lost"] = s.lost;
      lost_total += s.lost;
    }
    j["topics"].push_back(t);
  }
  j["lost_samples"] = lost_total;
  j["recorder_lost"] = lost;
  j["version"] = version;
  for (const auto& [k, v] : config) j["configuration"][k] = v.size();

  // A damaged or truncated file exits non-zero (after its summary), so that a script stops at it.
  const int rc = r.intact() ? 0 : 1;
  auto damaged_note = [&] {
    if (rc != 0)
      std::fprintf(stderr, "foresight info: %s is damaged (%s); `foresight recover %s --out FIXED.mcap` rewrites what is readable\n",
                   file.c_str(), r.has_footer ? "lost chunks or records" : r.stop_reason.c_str(), file.c_str());
    return rc;
  };
  if (json) {
    std::printf("%s\n", j.dump(1).c_str());
    std::fflush(stdout);
    return damaged_note();
  }
  std::printf("File:          %s\n", file.c_str());
  std::printf("Size:          %s\n", human_bytes(size).c_str());
  std::printf("Written by:    %s\n", r.library.c_str());
  if (complete) {
    std::printf("Complete:      yes (%llu chunks, summary and indexes)\n", static_cast<unsigned long long>(r.chunk_count));
  } else if (!r.intact()) {
    std::printf("Complete:      NO: %s; %llu intact chunks readable (`foresight recover %s`)\n",
                r.has_footer ? "damaged" : r.stop_reason.c_str(), static_cast<unsigned long long>(r.chunk_count),
                file.c_str());
    for (const auto& d : r.damage) std::printf("Lost:          %s\n", mcap::describe(d, r).c_str());
    if (r.has_summary && !r.damage.empty())
      std::printf("Lost in all:   %llu of %llu chunks, %llu of %llu messages\n",
                  static_cast<unsigned long long>(r.lost_chunks()), static_cast<unsigned long long>(r.summary_chunks),
                  static_cast<unsigned long long>(r.lost_messages()),
                  static_cast<unsigned long long>(r.summary_messages));
    if (r.data_crc_mismatch)
      std::printf("Damaged:       a record outside the chunks (metadata, schema, channel or message index): the "
                  "data section CRC does not match\n");
    if (!r.has_footer) std::printf("Lost:          the tail after offset %llu (the file ends before its footer)\n",
                                   static_cast<unsigned long long>(r.valid_bytes));
  }
  if (!recovery.empty()) {
    if (r.intact())
      std::printf("Complete:      NO: recovered from a damaged recording; indexed, but not the whole run\n");
    auto get = [&](const char* k) {
      auto it = recovery.find(k);
      return it == recovery.end() ? std::string("?") : it->second;
    };
    std::printf("Recovered:     from %s; chunks lost: %s (%s); messages lost: %s; log time lost: %s s%s\n",
                get("source").c_str(), get("lost_chunks").c_str(),
                get("lost_chunk_numbers").empty() ? "-" : get("lost_chunk_numbers").c_str(), get("lost_messages").c_str(),
                get("lost_log_time_s").empty() ? "-" : get("lost_log_time_s").c_str(),
                get("truncated") == "true" ? "; the tail after the last intact chunk" : "");
    std::printf("Recovery:      %s\n", get("reason").c_str());
  }
  std::printf("Duration:      %.3f s (log time %.3f s .. %.3f s)\n", duration_s,
              static_cast<double>(r.message_start_time) * 1e-9, static_cast<double>(r.message_end_time) * 1e-9);
  std::printf("Messages:      %llu\n", static_cast<unsigned long long>(r.message_count));
  std::printf("Lost samples:  %llu by sequence number", static_cast<unsigned long long>(lost_total));
  if (lost.count("total")) std::printf(" (recorder counted %s)", lost["total"].c_str());
  std::printf("\n");
  for (const auto& [k, v] : version) std::printf("Version:       %s = %s\n", k.c_str(), v.c_str());
  std::printf("Topics:\n");
  for (const auto& t : j["topics"]) {
    std::printf("  %-30s %-34s %8llu msgs %9.1f Hz", t["topic"].get<std::string>().c_str(),
                t["type"].get<std::string>().c_str(), static_cast<unsigned long long>(t["count"].get<uint64_t>()),
                t["rate_hz"].get<double>());
    if (t.contains("lost")) std::printf("  lost %llu", static_cast<unsigned long long>(t["lost"].get<uint64_t>()));
    std::printf("  [%s]\n", t["encoding"].get<std::string>().c_str());
  }
  if (!config.empty()) {
    std::printf("Configuration (print one with --config-text KEY):\n");
    for (const auto& [k, v] : config) std::printf("  %-14s %zu bytes\n", k.c_str(), v.size());
  }
  std::fflush(stdout);
  return damaged_note();
}

}  // namespace foresight::cmd
