// The recorder process: subscribes to every Foresight topic (or a chosen set) with reliable,
// keep-all readers and stores the CDR bytes DDS carried in an MCAP file, log time = the sample's
// stamp (sim time in lockstep). Counts lost samples per topic from the sequence numbers, stores the
// run's configuration and the software version as metadata, and ends when the plant's Health is
// FINISHED and every step stream has reached its last step (or on SIGINT/SIGTERM), closing the file
// properly. Chunks close every chunk_period_s of data time, so a SIGKILL loses at most that. A closed
// log pipe (SIGPIPE) does not stop it.
#include <CLI/CLI.hpp>
#include <dds/ddsi/ddsi_serdata.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cli.h"
#include "recorder_config.h"
#include "recording.h"
#include "recording/commands.h"
#include "recording_tools.h"
#include "runtime.h"

#ifndef FORESIGHT_RECORDER_VERSION
#define FORESIGHT_RECORDER_VERSION "unknown"
#endif

namespace foresight::cmd {

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("--meta: " + path + ": cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The sequence accounting of one topic of one robot.
struct SeqAccount {
  uint64_t count = 0, lost = 0, last = 0;
  bool any = false;
  void see(uint64_t seq) {
    ++count;
    if (any && seq > last + 1) lost += seq - last - 1;
    if (!any || seq > last) last = seq;
    any = true;
  }
};

// One recorded topic: its DDS reader, MCAP channel and sequence accounting per robot (every arm on
// the domain numbers its own steps).
struct Stream {
  const rec::TopicInfo* info;
  std::unique_ptr<rec::AnyReader> reader;
  uint16_t channel = 0;
  std::map<uint32_t, SeqAccount> robots;
};

}  // namespace

int recorder(int argc, char** argv) {
  CLI::App app{"Recorder: every topic (or --topics) to an MCAP file, CDR bytes as DDS carried them."};
  std::string config_path, name = "recorder", out, topics_arg, plant_name = "plant", compression, measures;
  std::vector<std::string> metas;
  app.add_option("--config", config_path, "RecorderConfig textproto (default: every topic to run.mcap, zstd)");
  app.add_option("--name", name, "component name (Health key, log prefix)");
  app.add_option("--out", out, "MCAP file to write (overrides out_file)");
  app.add_option("--topics", topics_arg, "comma-separated topics to record (short or full names; default: all)");
  app.add_option("--meta", metas, "KEY=FILE: store FILE's text as configuration metadata under KEY (repeatable)");
  app.add_option("--plant", plant_name, "component whose FINISHED Health ends the recording");
  std::vector<uint32_t> robots;
  app.add_option("--robots", robots, "robot ids of the arms recorded (comma-separated): the recording ends when every "
                 "one's plant has finished (default: the configuration's runtime.robot_id)")->delimiter(',');
  app.add_option("--compression", compression, "zstd, lz4 or none (overrides the configuration)");
  app.add_option("--measures", measures, "also write measures.json here at the end (overrides measures_file)");
  CLI11_PARSE(app, argc, argv);
  // The log may go to a pipe whose reader is gone (a launcher or shell that exited): a write to it
  // must fail (and be ignored), not kill the recorder before it has closed its file.
  std::signal(SIGPIPE, SIG_IGN);

  auto cfg = load_config(config_path, default_recorder());
  if (!out.empty()) cfg.set_out_file(out);
  if (!compression.empty()) cfg.set_compression(compression);
  if (!measures.empty()) cfg.set_measures_file(measures);
  if (!topics_arg.empty()) {
    cfg.clear_topics();
    for (const auto& t : rec::split_list(topics_arg)) cfg.add_topics(t);
  }
  const std::string dir = config_dir(config_path);
  const std::string out_file = out.empty() ? resolve_path(dir, cfg.out_file()) : out;

  std::vector<const rec::TopicInfo*> chosen;
  if (cfg.topics_size() == 0) {
    for (const auto& t : rec::topics()) chosen.push_back(&t);
  } else {
    for (const auto& t : cfg.topics()) {
      const rec::TopicInfo* ti = rec::find_topic(t);
      if (!ti) throw std::runtime_error("--topics: unknown topic '" + t + "'");
      if (std::find(chosen.begin(), chosen.end(), ti) == chosen.end()) chosen.push_back(ti);
    }
  }
  // The end of the run is seen on Health: it is always read, recorded only if chosen.
  const rec::TopicInfo* health_info = rec::find_topic("health");
  const bool record_health = std::find(chosen.begin(), chosen.end(), health_info) != chosen.end();
  if (!record_health) chosen.push_back(health_info);

  std::map<std::string, std::string> config_meta;
  for (const auto& m : metas) {
    const auto eq = m.find('=');
    if (eq == std::string::npos || eq == 0) throw std::runtime_error("--meta '" + m + "': expected KEY=FILE");
    config_meta[m.substr(0, eq)] = read_text(m.substr(eq + 1));
  }
  config_meta["recorder"] = to_text(cfg);

  mcap::WriterOptions wo;
  wo.compression = mcap::parse_compression(cfg.compression());
  wo.chunk_period_ns = static_cast<uint64_t>(std::min(cfg.chunk_period_s(), 0.25) * 1e9);
  wo.profile = "";
  wo.library = std::string("foresight ") + FORESIGHT_RECORDER_VERSION;
  mcap::Writer writer(out_file, wo);
  writer.add_metadata(rec::kVersionMetadata, {{"version", FORESIGHT_RECORDER_VERSION},
                                              {"recorder", name},
                                              {"clock", config::ClockMode_Name(cfg.runtime().clock())}});
  writer.add_metadata(rec::kConfigMetadata, config_meta);

  Node node(name, cfg.runtime(), cfg.dds());
  node.serve_robots(robots);  // READY and FINISHED to every arm recorded: each arm's plant waits for it
  std::vector<Stream> streams(chosen.size());
  std::map<const rec::TopicInfo*, uint16_t> schema_of;
  dds::WaitSet ws(node.participant());
  for (size_t i = 0; i < chosen.size(); ++i) {
    Stream& s = streams[i];
    s.info = chosen[i];
    const bool recorded = s.info != health_info || record_health;
    if (recorded) {
      auto it = schema_of.find(s.info);
      if (it == schema_of.end()) {
        const mcap::Schema sc = rec::schema_for(*s.info);
        it = schema_of.emplace(s.info, writer.add_schema(sc.name, sc.encoding, sc.data)).first;
      }
      s.channel = writer.add_channel(it->second, s.info->topic, "cdr", {{"type", s.info->type_name}});
    }
    // Every topic is read reliably and kept whole until taken: stream topics lose nothing, and the
    // latest-value topics (health, estimates) are matched with their transient-local writers.
    s.reader = rec::make_reader(*s.info, node.participant(), ws);
    if (!recorded) s.channel = UINT16_MAX;
  }
  StopWake wake(&ws);
  node.publish_health(LifeState::kReady);
  std::fprintf(stderr, "%s: recording %zu topics to %s\n", name.c_str(), chosen.size() - (record_health ? 0 : 1),
               out_file.c_str());

  const int64_t grace_ns = static_cast<int64_t>(cfg.runtime().step_timeout_s() * 1e9);
  // Per arm: whether its plant finished (and at which step) or failed.
  struct PlantEnd {
    bool finished = false, failed = false;
    uint64_t last_seq = 0;
  };
  std::map<uint32_t, PlantEnd> plants;
  for (uint32_t r : node.robots()) plants[r] = {};
  bool finished = false, failed = false;  // every arm's plant finished; one failed
  std::map<std::pair<uint32_t, std::string>, uint8_t> others;  // Health state of every other component, by (robot, name)
  const uint32_t own_robot = node.robot_id();
  uint64_t last_seq = 0;  // the own robot's plant's last step
  int64_t finished_at = 0;
  int64_t data_time = 0;  // latest sample stamp seen: the log time of stamp-less samples (Health)
  std::vector<uint8_t> bytes;
  std::vector<rec::Sample*> decoders;
  std::vector<std::unique_ptr<rec::Sample>> owned;
  for (auto& s : streams) {
    owned.push_back(std::make_unique<rec::Sample>(*s.info));
    decoders.push_back(owned.back().get());
  }
  uint64_t undecodable = 0;

  auto drain = [&](size_t i) {
    Stream& s = streams[i];
    constexpr uint32_t kBatch = 64;
    for (;;) {
      ddsi_serdata* sd[kBatch];
      dds_sample_info_t si[kBatch];
      const int n = dds::check(dds_takecdr(s.reader->reader(), sd, kBatch, si, DDS_ANY_STATE), "dds_takecdr");
      for (int k = 0; k < n; ++k) {
        if (si[k].valid_data) {
          const uint32_t size = ddsi_serdata_size(sd[k]);
          bytes.resize(size);
          ddsi_serdata_to_ser(sd[k], 0, size, bytes.data());
          rec::Sample& smp = *decoders[i];
          if (!smp.decode(bytes.data(), bytes.size())) {
            ++undecodable;
          } else {
            const uint64_t seq = s.info->seq(smp.get());
            int64_t stamp = s.info->stamp_ns(smp.get());
            if (s.info == health_info) {
              const auto& h = smp.as<foresight_msg_Health>();
              stamp = data_time;
              const auto arm = plants.find(h.robot_id);
              if (arm != plants.end() && plant_name != h.component && name != h.component)
                others[{h.robot_id, h.component}] = h.state;
              if (arm != plants.end() && plant_name == h.component) {
                PlantEnd& pe = arm->second;
                if (h.state == static_cast<uint8_t>(LifeState::kFinished) && !pe.finished) {
                  pe.finished = true;
                  pe.last_seq = h.last_seq;
                  if (h.robot_id == own_robot) last_seq = h.last_seq;
                  finished = std::all_of(plants.begin(), plants.end(), [](const auto& p) { return p.second.finished; });
                  if (finished) finished_at = steady_now_ns();
                } else if (h.state == static_cast<uint8_t>(LifeState::kFailed)) {
                  pe.failed = failed = true;
                }
              }
            } else {
              s.robots[s.info->robot_id(smp.get())].see(seq);
              data_time = std::max(data_time, stamp);
            }
            if (s.channel != UINT16_MAX) {
              const uint64_t t = static_cast<uint64_t>(std::max<int64_t>(stamp, 0));
              writer.write(s.channel, static_cast<uint32_t>(seq), t, t, bytes.data(), bytes.size());
            }
          }
        }
        ddsi_serdata_unref(sd[k]);
      }
      if (n < static_cast<int>(kBatch)) return;
    }
  };

  // Health of every other component (by name): the run is over when the plant has FINISHED, its
  // streams have delivered up to its last step, and every other component has finished too.
  auto is_plant_stream = [](const rec::TopicInfo* t) {
    const std::string n = t->short_name;
    return n == "joint_state" || n == "raw_wrench" || n == "plant_truth";
  };
  // A plant stream of an arm that has not reached that arm's last step.
  auto behind = [&](const Stream& s, uint32_t robot, const SeqAccount& a) {
    const auto p = plants.find(robot);
    return p != plants.end() && p->second.finished && is_plant_stream(s.info) && a.any && a.last < p->second.last_seq;
  };
  // Each arm's end of the run (run_end.h): its plant's FINISHED, its plant streams recorded up to
  // that plant's last step, and every other component of the arm ended; the recording is complete
  // when every arm's run is over.
  auto arm_end = [&](uint32_t robot, const PlantEnd& pe) {
    const LifeState plant = pe.failed ? LifeState::kFailed : pe.finished ? LifeState::kFinished : LifeState::kRunning;
    bool through_last = true;
    for (const auto& s : streams) {
      const auto a = s.robots.find(robot);
      if (a != s.robots.end() && behind(s, robot, a->second)) through_last = false;
    }
    std::vector<LifeState> awaited;
    for (const auto& [c, st] : others)
      if (c.first == robot) awaited.push_back(static_cast<LifeState>(st));
    return run_end(plant, through_last, awaited);
  };
  auto complete = [&]() {
    for (const auto& [r, pe] : plants)
      if (arm_end(r, pe) != RunEnd::kOver) return false;
    return true;
  };

  while (!stop_requested()) {
    const int woke = ws.wait(DDS_MSECS(200));
    for (size_t i = 0; i < streams.size(); ++i) drain(i);
    // Idle: close the open chunk so that it is on disk (a real-time run may pause).
    if (woke == 0) writer.flush();
    if (failed) {
      std::fprintf(stderr, "%s: %s reported FAILED; closing the recording\n", name.c_str(), plant_name.c_str());
      break;
    }
    if (complete()) break;
    if (finished && steady_now_ns() - finished_at > grace_ns) {
      std::string waiting;
      for (const auto& [c, st] : others)
        if (st < static_cast<uint8_t>(LifeState::kFinished))
          waiting += " " + (plants.size() > 1 ? arm_component_name(c.second, c.first) : c.second);
      std::fprintf(stderr, "%s: %.1f s after the plant finished, still waiting for:%s; closing\n", name.c_str(),
                   cfg.runtime().step_timeout_s(), waiting.empty() ? " plant streams" : waiting.c_str());
      break;
    }
  }
  for (size_t i = 0; i < streams.size(); ++i) drain(i);

  // Lost samples: gaps in the sequence numbers, and the tail a stream never delivered.
  std::map<std::string, std::string> lost;
  uint64_t total = 0;
  for (auto& s : streams) {
    if (!s.info->step_stream || s.channel == UINT16_MAX) continue;
    // The plant's streams end at its last step; the others' ends are their producers' business.
    uint64_t n = 0;
    for (auto& [r, a] : s.robots) {
      if (behind(s, r, a)) a.lost += plants[r].last_seq - a.last;
      n += a.lost;
    }
    lost[s.info->short_name] = std::to_string(n);
    total += n;
  }
  lost["total"] = std::to_string(total);
  lost["complete"] = finished ? "true" : "false";
  lost["last_seq"] = std::to_string(last_seq);
  lost["undecodable"] = std::to_string(undecodable);
  writer.add_metadata(rec::kLostMetadata, lost);
  writer.close();
  std::fprintf(stderr, "%s: %llu messages, %llu lost, to %s\n", name.c_str(),
               static_cast<unsigned long long>(writer.message_count()), static_cast<unsigned long long>(total),
               out_file.c_str());

  if (!cfg.measures_file().empty()) {
    const std::string mpath = out.empty() ? resolve_path(dir, cfg.measures_file()) : cfg.measures_file();
    std::ofstream m(mpath);
    m << measures_json(rec::measure_recording(rec::read_recording(out_file))) << "\n";
    if (!m) throw std::runtime_error(mpath + ": cannot be written");
  }
  node.publish_health(LifeState::kFinished, "", writer.message_count());
  if (failed) return 1;
  return stop_requested() && !finished ? 130 : 0;
}

}  // namespace foresight::cmd
