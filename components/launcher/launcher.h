// Starts components as separate OS processes, prefixes their log lines with their names, and stops
// them all at the end of a run, on Ctrl-C, or when one that is required fails.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <functional>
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
  config::RestartSettings restart;         // when it is started again after it ends (default: never)
  // The launch file's components it runs (their names and kinds): one, or a composed process's.
  std::vector<std::string> members, kinds;
  std::string health_key;                  // whose Health its status line shows (default: name)
  std::string realtime_note;               // its real-time settings in words
};

// How a child ended.
struct ChildResult {
  std::string name;
  int exit_code = -1;  // -1 if killed by a signal
  int signal = 0;
  bool required = true;
  double cpu_s = 0.0;             // user + system CPU time of the child (and its threads), s
  uint64_t context_switches = 0;  // voluntary + involuntary
  uint32_t restarts = 0;          // times it was started again before this end
  bool stopped_at_end = false;    // a RESTART_ALWAYS child stopped because the launch was over (not a failure)
  double ran_s = 0.0;             // how long its last process ran, s
};

// The wait before restart number n (1, 2, ...) of a policy: backoff_s doubling up to max_backoff_s, s.
double restart_delay_s(const config::RestartSettings& r, uint32_t n);
// Whether a policy starts a process again after this end (exit code, or signal when > 0), given
// the restarts it has used; a clean end (0) restarts only under RESTART_ALWAYS.
bool restart_wanted(const config::RestartSettings& r, int exit_code, int signal, uint32_t used);
// The restarts a policy allows (its max_restarts, 3 when 0; 0 under RESTART_NEVER).
uint32_t restart_limit(const config::RestartSettings& r);

// A group of child processes whose log lines it prefixes with their names, restarted by their
// policies. Move/copy deleted: it owns processes.
class ProcessGroup {
 public:
  // `env` entries are set (overriding) in every child's environment.
  explicit ProcessGroup(std::map<std::string, std::string> env);
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;
  ~ProcessGroup();
  // Forks and execs a child with stdout/stderr piped to the log pump. The child calls only
  // async-signal-safe functions before exec, so a group may fork while other threads run.
  void start(const ChildSpec& spec);
  // Where a component's Health state comes from (LifeState as int; -1 none seen; kNotAlive when its
  // Health writer lost its liveliness), for the status lines.
  void set_health_source(std::function<int(const std::string&)> f) { health_ = std::move(f); }
  // Shows one status line per child on stderr (alive, ready, running, failed, exited rc, restarting
  // in N s): on a terminal a block updated in place under the log, otherwise a line at each change.
  void show_status(bool on) { show_status_ = on; }
  // Blocks until every child has ended for good, a required one failed with no restart left (the
  // others are then stopped), a stop was requested, or timeout_s passed. A child whose policy
  // restarts it is started again after its back-off. When only RESTART_ALWAYS children remain (and
  // others ran), the launch is over and they are stopped. Returns true if every required child's
  // last end was exit code 0.
  bool wait_all(double timeout_s);
  // SIGTERM to every running child; SIGKILL after grace_s.
  void terminate_all(double grace_s = 3.0);
  const std::vector<ChildResult>& results() const { return results_; }
  // What ended the launch before its end, "" if nothing did: the first required child that failed
  // on its own, when and with its last error line ("emulator exited with code 1 after 0.4 s:
  // bind ..."), or the timeout; and when it did (steady_now_ns; 0: nothing).
  const std::string& failure() const { return failure_; }
  int64_t failure_ns() const { return failure_ns_; }
  // Number of children still running.
  int running() const;

 private:
  struct Child {
    ChildSpec spec;
    pid_t pid = 0;
    int out_fd = -1;
    std::string partial;
    bool done = false;           // ended for good (its result is in results_)
    bool exited = false;         // the current process ended (a restart may be pending)
    int64_t restart_at_ns = 0;   // a restart is pending until then (0: none)
    uint32_t restarts = 0;
    int64_t started_ns = 0;
    ChildResult last;            // how the current process ended
    std::string shown;           // the status line last shown
    std::string last_error;      // its last log line that says "error" (else its last line)
    int health_at_start = -1;    // the Health state seen when it was (re)started: its predecessor's
  };
  void fork_child(Child& c);
  void pump(int timeout_ms);
  void reap(bool stopping);
  void restart_due();
  void log_line(const std::string& name, const std::string& text);
  std::string status_of(const Child& c) const;
  void update_status(bool force);
  void erase_block();
  void draw_block();
  std::map<std::string, std::string> env_;
  std::vector<Child> children_;
  std::vector<ChildResult> results_;
  std::string failure_;
  int64_t failure_ns_ = 0;
  std::function<int(const std::string&)> health_;
  bool show_status_ = false;
  bool tty_ = false;
  bool over_ = false;            // every child without RESTART_ALWAYS has ended
  int block_lines_ = 0;          // status lines drawn under the log (terminal)
  int64_t drawn_ns_ = 0;
};

// ProcessGroup's health-source value of a component whose Health writer lost its liveliness.
constexpr int kNotAlive = 101;

// The argv of a launch file's component: `foresight <kind> --config <config> --name <name> args`,
// and its real-time settings (its own, else the launch file's; components/core/realtime.h) in its
// environment when they are not the defaults. `$(dirname)` in an argument is the launch file's
// folder (absolute), as in ROS 2 launch files: a run folder moved elsewhere still finds its files.
ChildSpec child_for(const config::LaunchFile& l, const config::ComponentLaunch& c, const std::string& launch_dir);

// The processes of a launch file, in its order: a component of its own (child_for), or, for the
// components that name one `process`, one `foresight group` process running them all, with the
// real-time settings of its most urgent member and the plant's latency file (at the place of the
// process's first component).
std::vector<ChildSpec> processes_for(const config::LaunchFile& l, const std::string& launch_dir);

// `arg` with every `$(dirname)` replaced by the absolute path of `launch_dir`.
std::string substitute_dirname(const std::string& arg, const std::string& launch_dir);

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
  // How long a Health writer may be silent past its liveliness lease before its component counts
  // as gone (another host's) or not alive (this host's), ms.
  static constexpr int kLapseGraceMs = 2000;
  // Latest Health state of any component, this host's too (LifeState as int, -1 if never seen,
  // kNotAlive once its writer lost its liveliness before it finished).
  int state_of(const std::string& component) const;

 private:
  void run();
  std::string host_;
  std::map<std::string, std::string> hosts_;
  mutable std::mutex mu_;
  std::map<std::string, int> state_;  // component -> latest Health.state seen (other hosts)
  std::map<std::string, int> own_;    // component -> latest Health.state seen (this host)
  // Components whose Health writer lost its liveliness before they finished, and since when
  // (steady clock, ns): gone (or hung) only once the lapse outlasts kLapseGraceMs; a busy host's
  // shorter lapse is no news.
  std::map<std::string, int64_t> lapsed_since_;
  std::atomic<bool> done_{false};
  struct Dds;
  std::unique_ptr<Dds> dds_;
  std::thread thread_;
};

// Runs one host's part of a launch file (launch_for_host): its components, with the Cyclone
// configuration generated for the host, reporting the other hosts' components as they appear.
int run_launch_host(const config::LaunchFile& launch, const std::string& launch_dir, const std::string& host);

}  // namespace foresight
