// Starts components as separate OS processes, prefixes their log lines with their names, and stops
// them all at the end of a run, on Ctrl-C, or when one that is required fails.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "config.pb.h"
#include "data_paths.h"  // self_exe(): children are started from it

namespace foresight {

// One child process: its name (log prefix), argv (argv[0] is the program), and whether the group
// fails when it does.
struct ChildSpec {
  std::string name;
  std::vector<std::string> argv;
  bool required = true;
  std::map<std::string, std::string> env;  // set in this child's environment only (over the group's)
};

// How a child ended.
struct ChildResult {
  std::string name;
  int exit_code = -1;  // -1 if killed by a signal
  int signal = 0;
  bool required = true;
  double cpu_s = 0.0;             // user + system CPU time of the child (and its threads), s
  uint64_t context_switches = 0;  // voluntary + involuntary
};

// A group of child processes with a log pump thread. Move/copy deleted: it owns processes.
class ProcessGroup {
 public:
  // `env` entries are set (overriding) in every child's environment.
  explicit ProcessGroup(std::map<std::string, std::string> env);
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;
  ~ProcessGroup();
  // Forks and execs a child with stdout/stderr piped to the log pump.
  void start(const ChildSpec& spec);
  // Blocks until every child has exited, a required one failed (the others are then stopped), a
  // stop was requested, or timeout_s passed. Returns true if every required child exited 0.
  bool wait_all(double timeout_s);
  // SIGTERM to every running child; SIGKILL after grace_s.
  void terminate_all(double grace_s = 3.0);
  const std::vector<ChildResult>& results() const { return results_; }
  // Number of children still running.
  int running() const;

 private:
  void pump(int timeout_ms);
  void reap();
  struct Child {
    ChildSpec spec;
    pid_t pid;
    int out_fd;
    std::string partial;
    bool done;
  };
  std::map<std::string, std::string> env_;
  std::vector<Child> children_;
  std::vector<ChildResult> results_;
};

// The argv of a launch file's component: `foresight <kind> --config <config> --name <name> args`,
// and its real-time settings (its own, else the launch file's; components/realtime.h) in its
// environment when they are not the defaults.
ChildSpec child_for(const config::LaunchFile& l, const config::ComponentLaunch& c, const std::string& launch_dir);

// Environment that makes every child use the launch file's DDS settings.
std::map<std::string, std::string> launch_env(const config::DdsConfig& dds);

// Runs a launch file to the end; returns the process exit code (0 only if every required child
// exited 0).
int run_launch(const config::LaunchFile& launch, const std::string& launch_dir);

// ---- one launch file over several machines

// Reports on this host the other hosts' components as their Health appears on the domain (first
// seen, then ready, finished, failed): a thread with a participant of its own that only reads Health.
// Move/copy deleted: it owns a thread.
class HostWatch {
 public:
  // `dds`: this host's settings (host_dds); `hosts`: every component's host (component_hosts).
  HostWatch(const config::DdsConfig& dds, std::string host, std::map<std::string, std::string> hosts);
  HostWatch(const HostWatch&) = delete;
  HostWatch& operator=(const HostWatch&) = delete;
  ~HostWatch();
  // One line per component of the other hosts: its host and the last state seen ("never seen").
  std::string summary() const;

 private:
  void run();
  std::string host_;
  std::map<std::string, std::string> hosts_;
  mutable std::mutex mu_;
  std::map<std::string, int> state_;  // component -> latest Health.state seen
  std::atomic<bool> done_{false};
  struct Dds;
  std::unique_ptr<Dds> dds_;
  std::thread thread_;
};

// Runs one host's part of a launch file (launch_for_host): its components, with the Cyclone
// configuration generated for the host, reporting the other hosts' components as they appear.
int run_launch_host(const config::LaunchFile& launch, const std::string& launch_dir, const std::string& host);

}  // namespace foresight
