// `foresight replay FILE`: publishes a recording's samples on their topics (all or --topics, with
// --remap), paced at a rate factor of the recorded time (--rate), or in lockstep (--lockstep):
// step k's inputs are published, then the replay waits for the component under test's answer of
// step k (--answer, default joint_torque_command) and compares it bit for bit with the recorded
// one. In lockstep the replay stands in for the plant (its Health is named "plant" unless --name
// says otherwise), so a controller process runs against it unchanged.
#include <CLI/CLI.hpp>
#include <dds/ddsi/ddsi_serdata.h>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "recorder_config.h"
#include "recording.h"
#include "recording/commands.h"
#include "runtime.h"

namespace foresight::cmd {

namespace {

void sleep_until_ns(int64_t t) {
  const int64_t left = t - steady_now_ns();
  if (left <= 0) return;
  timespec ts{static_cast<time_t>(left / 1000000000), static_cast<long>(left % 1000000000)};
  nanosleep(&ts, nullptr);
}

}  // namespace

int replay(int argc, char** argv) {
  CLI::App app{"Publish a recording's samples: paced by a rate factor, or in lockstep with a component under test."};
  std::string file, topics_arg, config_path, name, answer = "joint_torque_command", wait_for_arg;
  std::vector<std::string> remaps;
  double rate = 1.0;
  bool lockstep = false, check = false;
  int domain = -1;
  app.add_option("file", file, "MCAP recording")->required();
  app.add_option("--topics", topics_arg, "comma-separated topics to publish (default: all; in lockstep: the inputs)");
  app.add_option("--remap", remaps, "FROM:=TO: publish topic FROM under the name TO (repeatable)");
  app.add_option("--rate", rate, "pace at this factor of recorded time (0: as fast as possible)");
  app.add_flag("--lockstep", lockstep, "publish step by step, each after the answer to the previous one");
  app.add_option("--answer", answer, "in lockstep: the topic whose sample of step k answers step k");
  app.add_option("--wait-for", wait_for_arg, "components to await READY before starting (lockstep default: controller)");
  app.add_flag("--check", check, "in lockstep: exit 1 unless every answer is bit-identical to the recorded one");
  app.add_option("--config", config_path, "RecorderConfig textproto for the runtime and DDS settings");
  app.add_option("--domain", domain, "DDS domain (overrides the configuration)");
  app.add_option("--name", name, "component name of the replay's Health (default: plant in lockstep, else replay)");
  CLI11_PARSE(app, argc, argv);

  auto cfg = load_config(config_path, default_recorder());
  if (domain >= 0) cfg.mutable_dds()->set_domain_id(static_cast<uint32_t>(domain));
  if (name.empty()) name = lockstep ? "plant" : "replay";
  const rec::TopicInfo* answer_info = rec::find_topic(answer);
  if (lockstep && !answer_info) throw std::runtime_error("--answer: unknown topic '" + answer + "'");

  std::map<std::string, std::string> remap;
  for (const auto& r : remaps) {
    const auto at = r.find(":=");
    if (at == std::string::npos || at == 0) throw std::runtime_error("--remap '" + r + "': expected FROM:=TO");
    const rec::TopicInfo* ti = rec::find_topic(r.substr(0, at));
    remap[ti ? ti->topic : r.substr(0, at)] = r.substr(at + 2);
  }

  const rec::Recording recd = rec::read_recording_for(name, "replaying", file);
  std::set<std::string> publish;
  if (!topics_arg.empty()) {
    for (const auto& t : rec::split_list(topics_arg)) {
      const rec::TopicInfo* ti = rec::find_topic(t);
      if (!ti) throw std::runtime_error("--topics: unknown topic '" + t + "'");
      publish.insert(ti->topic);
    }
  } else {
    for (const auto& [id, ch] : recd.scan.channels) {
      const rec::TopicInfo* ti = rec::find_topic(ch.topic);
      if (!ti || std::string(ti->short_name) == "health") continue;
      // In lockstep the component under test produces its answer and its status itself.
      if (lockstep && (ti == answer_info || std::string(ti->short_name) == "controller_status" ||
                       std::string(ti->short_name) == "joint_torque_command"))
        continue;
      publish.insert(ti->topic);
    }
  }

  Node node(name, cfg.runtime(), cfg.dds());
  std::map<uint16_t, std::unique_ptr<rec::AnyWriter>> writers;
  std::map<uint16_t, std::unique_ptr<rec::Sample>> samples;
  for (const auto& [id, ch] : recd.scan.channels) {
    if (!publish.count(ch.topic)) continue;
    const rec::TopicInfo* ti = rec::find_topic(ch.topic);
    auto it = remap.find(ch.topic);
    writers[id] = rec::make_writer(*ti, node.participant(), it == remap.end() ? "" : it->second);
    samples[id] = std::make_unique<rec::Sample>(*ti);
  }
  dds::WaitSet ws(node.participant());
  std::unique_ptr<rec::AnyReader> answer_r;
  if (lockstep) answer_r = rec::make_reader(*answer_info, node.participant(), ws);
  ws.attach(node.health_reader());
  StopWake wake(&ws);
  node.publish_health(LifeState::kReady);

  std::vector<std::string> wait_for = rec::split_list(wait_for_arg);
  if (wait_for.empty() && lockstep) wait_for = {"controller"};
  if (!node.wait_ready(wait_for, cfg.runtime().start_timeout_s())) {
    node.publish_health(LifeState::kFailed, "components not ready");
    std::fprintf(stderr, "%s: components not ready after %.1f s\n", name.c_str(), cfg.runtime().start_timeout_s());
    return 1;
  }
  node.publish_health(LifeState::kRunning);

  uint64_t published = 0, undecodable = 0;
  auto publish_one = [&](const rec::Recording::Message& m) {
    auto w = writers.find(m.channel_id);
    if (w == writers.end()) return;
    rec::Sample& s = *samples[m.channel_id];
    if (!s.decode(m.data.data(), m.data.size())) {
      ++undecodable;
      return;
    }
    w->second->write(s.get());
    ++published;
  };

  uint64_t last_seq = 0, answered = 0, identical = 0, differing = 0, missing = 0;
  bool failed = false;
  if (!lockstep) {
    const int64_t start = steady_now_ns();
    const uint64_t t0 = recd.messages.empty() ? 0 : recd.messages.front().log_time_ns;
    for (const auto& m : recd.messages) {
      if (stop_requested()) break;
      if (rate > 0) sleep_until_ns(start + static_cast<int64_t>(static_cast<double>(m.log_time_ns - t0) / rate));
      publish_one(m);
      if (writers.count(m.channel_id)) last_seq = std::max<uint64_t>(last_seq, m.sequence);
    }
  } else {
    // The recorded answers, by step, to compare with.
    std::map<uint64_t, const std::vector<uint8_t>*> recorded;
    std::map<uint64_t, std::vector<const rec::Recording::Message*>> steps;
    for (const auto& m : recd.messages) {
      const std::string topic = recd.topic_of(m.channel_id);
      if (topic == answer_info->topic) recorded[m.sequence] = &m.data;
      if (writers.count(m.channel_id)) steps[m.sequence].push_back(&m);
    }
    const int64_t step_timeout_ns = static_cast<int64_t>(cfg.runtime().step_timeout_s() * 1e9);
    std::vector<uint8_t> bytes;
    rec::Sample got(*answer_info);
    // Steps after the last recorded answer (the plant's final state) are published, not awaited.
    const uint64_t last_answer = recorded.empty() ? UINT64_MAX : recorded.rbegin()->first;
    for (const auto& [k, msgs] : steps) {
      if (stop_requested()) break;
      for (const auto* m : msgs) publish_one(*m);
      last_seq = k;
      if (k > last_answer) continue;
      bool have = false;
      const int64_t deadline = steady_now_ns() + step_timeout_ns;
      while (!have && !stop_requested()) {
        constexpr uint32_t kBatch = 16;
        ddsi_serdata* sd[kBatch];
        dds_sample_info_t si[kBatch];
        const int n = dds::check(dds_takecdr(answer_r->reader(), sd, kBatch, si, DDS_ANY_STATE), "dds_takecdr");
        for (int i = 0; i < n; ++i) {
          if (si[i].valid_data) {
            const uint32_t size = ddsi_serdata_size(sd[i]);
            bytes.resize(size);
            ddsi_serdata_to_ser(sd[i], 0, size, bytes.data());
            if (got.decode(bytes.data(), bytes.size()) && answer_info->seq(got.get()) == k) {
              have = true;
              ++answered;
              auto r = recorded.find(k);
              if (r == recorded.end()) ++missing;
              else if (*r->second == bytes) ++identical;
              else {
                if (differing == 0)
                  std::fprintf(stderr, "%s: the answer of step %llu differs from the recorded one\n", name.c_str(),
                               static_cast<unsigned long long>(k));
                ++differing;
              }
            }
          }
          ddsi_serdata_unref(sd[i]);
        }
        if (have) break;
        const int64_t left = deadline - steady_now_ns();
        if (left <= 0) break;
        ws.wait(std::min<int64_t>(left, DDS_MSECS(500)));
        node.drain_health();
      }
      if (!have && !stop_requested()) {
        std::fprintf(stderr, "%s: no %s for step %llu within %.1f s\n", name.c_str(), answer_info->topic,
                     static_cast<unsigned long long>(k), cfg.runtime().step_timeout_s());
        failed = true;
        break;
      }
    }
  }
  node.publish_health(failed ? LifeState::kFailed : LifeState::kFinished, "", last_seq);
  std::printf("replayed %llu samples of %zu topics from %s\n", static_cast<unsigned long long>(published),
              writers.size(), file.c_str());
  if (undecodable) std::printf("%llu samples could not be decoded\n", static_cast<unsigned long long>(undecodable));
  if (lockstep) {
    std::printf("%llu steps answered on %s: %llu bit-identical to the recording, %llu differ, %llu not recorded\n",
                static_cast<unsigned long long>(answered), answer_info->topic, static_cast<unsigned long long>(identical),
                static_cast<unsigned long long>(differing), static_cast<unsigned long long>(missing));
  }
  if (failed) return 1;
  if (check && (differing > 0 || missing > 0 || answered == 0)) return 1;
  return stop_requested() ? 130 : 0;
}

}  // namespace foresight::cmd
