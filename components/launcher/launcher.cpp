#include "launcher.h"

#include <algorithm>
#include <filesystem>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include <google/protobuf/text_format.h>

#include "cli.h"
#include "cyclone.h"
#include "launch_config.h"
#include "realtime.h"
#include "runtime.h"

extern char** environ;

namespace foresight {

double restart_delay_s(const config::RestartSettings& r, uint32_t n) {
  const double first = r.backoff_s() > 0 ? r.backoff_s() : 1.0;
  const double most = r.max_backoff_s() > 0 ? r.max_backoff_s() : 30.0;
  double d = first;
  for (uint32_t i = 1; i < n && d < most; ++i) d *= 2.0;
  return std::min(d, most);
}

uint32_t restart_limit(const config::RestartSettings& r) {
  if (r.policy() == config::RESTART_NEVER) return 0;
  return r.max_restarts() > 0 ? r.max_restarts() : 3;
}

bool restart_wanted(const config::RestartSettings& r, int exit_code, int signal, uint32_t used) {
  if (used >= restart_limit(r)) return false;
  const bool failed = signal > 0 || exit_code != 0;
  return r.policy() == config::RESTART_ALWAYS || (r.policy() == config::RESTART_ON_FAILURE && failed);
}

ProcessGroup::ProcessGroup(std::map<std::string, std::string> env) : env_(std::move(env)), tty_(isatty(STDERR_FILENO) == 1) {}

ProcessGroup::~ProcessGroup() {
  if (running() > 0) terminate_all(1.0);
  for (auto& c : children_)
    if (c.out_fd >= 0) close(c.out_fd);
}

void ProcessGroup::start(const ChildSpec& spec) {
  Child c;
  c.spec = spec;
  children_.push_back(std::move(c));
  fork_child(children_.back());
}

void ProcessGroup::fork_child(Child& c) {
  // Everything the child needs is made here: between fork and exec it may only call
  // async-signal-safe functions (other threads of the launcher may hold the allocator's locks).
  std::map<std::string, std::string> env;
  for (char** e = environ; *e; ++e) {
    const std::string kv = *e;
    const size_t eq = kv.find('=');
    if (eq != std::string::npos) env[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  for (const auto& [k, v] : env_) env[k] = v;
  for (const auto& [k, v] : c.spec.env) env[k] = v;
  std::vector<std::string> env_text;
  for (const auto& [k, v] : env) env_text.push_back(k + "=" + v);
  std::vector<char*> envp, args;
  for (auto& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);
  for (const auto& a : c.spec.argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  static const char kExecFailed[] = "exec failed\n";

  if (c.out_fd >= 0) {  // the previous process's output, to its end
    pump(0);
    if (c.out_fd >= 0) {
      close(c.out_fd);
      c.out_fd = -1;
    }
  }
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("pipe failed: " + std::string(std::strerror(errno)));
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed: " + std::string(std::strerror(errno)));
  if (pid == 0) {
    // The child dies with its launcher, even one killed by SIGKILL; if the launcher died before
    // the request took effect, the child is already orphaned and leaves at once.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(128 + SIGTERM);
    dup2(fds[1], STDOUT_FILENO);
    dup2(fds[1], STDERR_FILENO);
    close(fds[0]);
    close(fds[1]);
    execve(args[0], args.data(), envp.data());
    if (write(STDERR_FILENO, kExecFailed, sizeof kExecFailed - 1) < 0) _exit(127);
    _exit(127);
  }
  close(fds[1]);
  fcntl(fds[0], F_SETFL, O_NONBLOCK);
  c.pid = pid;
  c.out_fd = fds[0];
  c.partial.clear();
  c.exited = false;
  c.restart_at_ns = 0;
  c.started_ns = steady_now_ns();
  c.health_at_start = health_ ? health_(c.spec.health_key.empty() ? c.spec.name : c.spec.health_key) : -1;
}

int ProcessGroup::running() const {
  int n = 0;
  for (const auto& c : children_) n += !c.exited;
  return n;
}

void ProcessGroup::erase_block() {
  if (block_lines_ == 0) return;
  std::fprintf(stderr, "\x1b[%dA\x1b[J", block_lines_);
  block_lines_ = 0;
}

void ProcessGroup::draw_block() {
  for (const auto& c : children_) std::fprintf(stderr, "launch: %-12s %s\x1b[K\n", c.spec.name.c_str(), status_of(c).c_str());
  block_lines_ = static_cast<int>(children_.size());
  drawn_ns_ = steady_now_ns();
}

void ProcessGroup::log_line(const std::string& name, const std::string& text) {
  const bool block = show_status_ && tty_;
  if (block) erase_block();
  if (name.empty()) std::fprintf(stderr, "%s\n", text.c_str());
  else std::fprintf(stderr, "[%s] %s\n", name.c_str(), text.c_str());
  if (block) draw_block();
}

std::string ProcessGroup::status_of(const Child& c) const {
  char b[160];
  if (c.restart_at_ns != 0) {
    const double left_s = std::max(0.0, 1e-9 * static_cast<double>(c.restart_at_ns - steady_now_ns()));
    // On a terminal the countdown moves; as plain lines, the delay is said once.
    std::snprintf(b, sizeof b, "restarting in %.1f s (restart %u of %u)",
                  tty_ ? left_s : restart_delay_s(c.spec.restart, c.restarts + 1), c.restarts + 1,
                  restart_limit(c.spec.restart));
    return b;
  }
  if (c.exited) {
    if (c.last.signal) std::snprintf(b, sizeof b, "killed by signal %d (%s)", c.last.signal, strsignal(c.last.signal));
    else if (c.last.exit_code == 0) std::snprintf(b, sizeof b, "exited rc 0");
    else std::snprintf(b, sizeof b, "failed: exited rc %d", c.last.exit_code);
    return b;
  }
  int h = health_ ? health_(c.spec.health_key.empty() ? c.spec.name : c.spec.health_key) : -1;
  if (c.restarts > 0 && h == c.health_at_start) h = -1;  // still its predecessor's Health
  std::string s;
  switch (h) {
    case static_cast<int>(LifeState::kReady):
      // A component stays READY through the run; the plant alone says RUNNING.
      s = health_("plant") == static_cast<int>(LifeState::kRunning) ? "running" : "ready";
      break;
    case static_cast<int>(LifeState::kRunning): s = "running"; break;
    case static_cast<int>(LifeState::kFinished): s = "finished, exiting"; break;
    case static_cast<int>(LifeState::kFailed): s = "failed (its Health), exiting"; break;
    case kNotAlive: s = "not alive: no sign of life on DDS (hung?)"; break;
    default: s = "alive"; break;  // no Health yet (or a process without one)
  }
  std::snprintf(b, sizeof b, "%s (pid %d)", s.c_str(), static_cast<int>(c.pid));
  s = b;
  if (c.restarts > 0) s += ", restarted " + std::to_string(c.restarts) + "x";
  return s;
}

void ProcessGroup::update_status(bool force) {
  if (!show_status_) return;
  if (tty_) {
    bool changed = force;
    for (auto& c : children_) {
      const std::string s = status_of(c);
      changed = changed || s != c.shown;
      c.shown = s;
    }
    if (changed || steady_now_ns() - drawn_ns_ > 1'000'000'000) {
      erase_block();
      draw_block();
    }
    return;
  }
  for (auto& c : children_) {
    const std::string s = status_of(c);
    if (s == c.shown) continue;
    c.shown = s;
    std::fprintf(stderr, "launch: %s: %s\n", c.spec.name.c_str(), s.c_str());
  }
}

void ProcessGroup::pump(int timeout_ms) {
  std::vector<pollfd> p;
  std::vector<size_t> idx;
  for (size_t i = 0; i < children_.size(); ++i) {
    if (children_[i].out_fd >= 0) {
      p.push_back({children_[i].out_fd, POLLIN, 0});
      idx.push_back(i);
    }
  }
  if (p.empty()) {
    usleep(static_cast<useconds_t>(timeout_ms) * 1000u);
    return;
  }
  if (poll(p.data(), p.size(), timeout_ms) <= 0) return;
  for (size_t j = 0; j < p.size(); ++j) {
    if (!(p[j].revents & (POLLIN | POLLHUP))) continue;
    Child& c = children_[idx[j]];
    char buf[4096];
    for (;;) {
      const ssize_t n = read(c.out_fd, buf, sizeof buf);
      if (n > 0) {
        c.partial.append(buf, static_cast<size_t>(n));
        size_t pos;
        while ((pos = c.partial.find('\n')) != std::string::npos) {
          const std::string line = c.partial.substr(0, pos);
          if (line.find("error") != std::string::npos || c.last_error.find("error") == std::string::npos)
            if (line.find_first_not_of(" \t\r") != std::string::npos) c.last_error = line;
          log_line(c.spec.name, line);
          c.partial.erase(0, pos + 1);
        }
        continue;
      }
      if (n == 0) {  // end of file: the child closed its output
        if (!c.partial.empty()) {
          if (c.partial.find("error") != std::string::npos || c.last_error.find("error") == std::string::npos) c.last_error = c.partial;
          log_line(c.spec.name, c.partial);
        }
        c.partial.clear();
        close(c.out_fd);
        c.out_fd = -1;
      }
      break;
    }
  }
}

void ProcessGroup::reap(bool stopping) {
  for (auto& c : children_) {
    if (c.exited) continue;
    int status = 0;
    rusage ru{};
    const pid_t r = wait4(c.pid, &status, WNOHANG, &ru);
    if (r != c.pid) continue;
    c.exited = true;
    ChildResult res;
    res.name = c.spec.name;
    res.required = c.spec.required;
    res.restarts = c.restarts;
    res.stopped_at_end = over_;
    if (WIFEXITED(status)) res.exit_code = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) res.signal = WTERMSIG(status);
    res.cpu_s = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
                1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
    res.context_switches = static_cast<uint64_t>(ru.ru_nvcsw + ru.ru_nivcsw);
    c.last = res;
    const double ran_s = 1e-9 * static_cast<double>(steady_now_ns() - c.started_ns);
    res.ran_s = ran_s;
    c.last.ran_s = ran_s;
    if (!stopping && restart_wanted(c.spec.restart, res.exit_code, res.signal, c.restarts)) {
      const double wait_s = restart_delay_s(c.spec.restart, c.restarts + 1);
      c.restart_at_ns = steady_now_ns() + static_cast<int64_t>(wait_s * 1e9);
      char b[256];
      std::snprintf(b, sizeof b, "launch: %s (pid %d) %s %d after %.1f s; restarting in %.1f s (restart %u of %u)",
                    c.spec.name.c_str(), static_cast<int>(c.pid), res.signal ? "ended by signal" : "exited with code",
                    res.signal ? res.signal : res.exit_code, ran_s, wait_s, c.restarts + 1,
                    restart_limit(c.spec.restart));
      log_line("", b);
      continue;
    }
    c.done = true;
    results_.push_back(res);
  }
}

void ProcessGroup::restart_due() {
  const int64_t now = steady_now_ns();
  for (auto& c : children_) {
    if (c.restart_at_ns == 0 || now < c.restart_at_ns) continue;
    ++c.restarts;
    c.spec.env[kRestartEnv] = std::to_string(c.restarts);  // it joins a run in progress
    fork_child(c);
    char b[160];
    std::snprintf(b, sizeof b, "launch: %s started again (pid %d, restart %u of %u)", c.spec.name.c_str(),
                  static_cast<int>(c.pid), c.restarts, restart_limit(c.spec.restart));
    log_line("", b);
  }
}

bool ProcessGroup::wait_all(double timeout_s) {
  const int64_t deadline = steady_now_ns() + static_cast<int64_t>(timeout_s * 1e9);
  bool ok = true;
  bool stopping = false;
  auto stop = [&](const std::string& why) {
    log_line("", why);
    ok = false;
    stopping = true;
    terminate_all();
  };
  update_status(true);
  for (;;) {
    pump(100);
    reap(stopping);
    if (!stopping) restart_due();
    for (const auto& r : results_) {
      if (r.required && !r.stopped_at_end && (r.exit_code != 0 || r.signal) && !stopping) {
        const Child* c = nullptr;
        for (const auto& k : children_)
          if (k.spec.name == r.name) c = &k;
        char b[200];
        std::snprintf(b, sizeof b, "%s %s %d after %.1f s%s", r.name.c_str(), r.signal ? "was ended by signal" : "exited with code",
                      r.signal ? r.signal : r.exit_code, r.ran_s, r.restarts > 0 ? ", no restart left" : "");
        failure_ = b;
        // Its last error line, without the program's own prefix ("foresight gateway: error: ").
        std::string last = c ? c->last_error : "";
        if (const size_t e = last.find("error: "); e != std::string::npos && last.rfind("foresight ", 0) == 0) last.erase(0, e + 7);
        if (!last.empty()) failure_ += ": " + last;
        failure_ns_ = steady_now_ns();
        stop("launch: " + std::string(b) + "; stopping the others");
      }
    }
    if (!stopping && stop_requested()) stop("launch: stop requested; stopping every component");
    if (!stopping && steady_now_ns() > deadline) {
      char b[120];
      std::snprintf(b, sizeof b, "timeout after %.0f s (the launch file's timeout_s)", timeout_s);
      failure_ = b;
      failure_ns_ = steady_now_ns();
      stop("launch: " + std::string(b) + "; stopping every component");
    }
    // The launch is over once every child without RESTART_ALWAYS has ended for good.
    bool others = false, others_left = false, always_left = false;
    for (const auto& c : children_) {
      const bool always = c.spec.restart.policy() == config::RESTART_ALWAYS;
      if (!always) others = true;
      if (!c.done) (always ? always_left : others_left) = true;
    }
    if (!stopping && others && !others_left && always_left) {
      stopping = true;
      over_ = true;
      log_line("", "launch: every other component has ended; stopping those restarted always");
      terminate_all();
    }
    update_status(false);
    if (stopping || !others_left) {
      // Pending restarts are cancelled: their last end is their result.
      for (auto& c : children_) {
        if (c.done || !c.exited) continue;
        c.restart_at_ns = 0;
        c.done = true;
        results_.push_back(c.last);
      }
    }
    bool all_done = true;
    for (const auto& c : children_) all_done = all_done && c.done;
    if (all_done) break;
  }
  for (int i = 0; i < 5; ++i) pump(10);  // last lines
  update_status(true);
  for (const auto& r : results_)
    if (r.required && !r.stopped_at_end && (r.exit_code != 0 || r.signal)) ok = false;
  return ok;
}

void ProcessGroup::terminate_all(double grace_s) {
  for (auto& c : children_) {
    c.restart_at_ns = 0;
    if (!c.exited) kill(c.pid, SIGTERM);
  }
  const int64_t deadline = steady_now_ns() + static_cast<int64_t>(grace_s * 1e9);
  while (running() > 0 && steady_now_ns() < deadline) {
    pump(50);
    reap(true);
  }
  for (auto& c : children_)
    if (!c.exited) kill(c.pid, SIGKILL);
  while (running() > 0) {
    pump(20);
    reap(true);
  }
}

std::string substitute_dirname(const std::string& arg, const std::string& launch_dir) {
  static const std::string kDirname = "$(dirname)";
  std::string out = arg;
  const std::string dir = std::filesystem::absolute(launch_dir.empty() ? std::string(".") : launch_dir).lexically_normal().string();
  for (size_t at = out.find(kDirname); at != std::string::npos; at = out.find(kDirname, at + dir.size()))
    out.replace(at, kDirname.size(), dir);
  return out;
}

ChildSpec child_for(const config::LaunchFile& l, const config::ComponentLaunch& c, const std::string& launch_dir) {
  ChildSpec s;
  const config::RealtimeSettings rt = effective_realtime(l, c);
  if (rt.ByteSizeLong() > 0) {
    std::string text;
    google::protobuf::TextFormat::Printer p;
    p.SetSingleLineMode(true);
    p.PrintToString(rt, &text);
    while (!text.empty() && text.back() == ' ') text.pop_back();
    s.env[kRealtimeEnv] = text;
  }
  s.name = component_name(c);
  s.realtime_note = describe(rt);
  s.members = {s.name};
  s.kinds = {c.kind()};
  s.required = true;
  s.restart = c.restart();
  s.argv = {self_exe(), c.kind()};
  if (!c.config().empty()) {
    s.argv.push_back("--config");
    s.argv.push_back(resolve_path(launch_dir, c.config()));
  }
  s.argv.push_back("--name");
  s.argv.push_back(s.name);
  for (const auto& a : c.args()) s.argv.push_back(substitute_dirname(a, launch_dir));
  // A plant or gateway in real time writes its loop latency beside its configuration (a moved run
  // folder keeps it there).
  if (is_plant_kind(c.kind())) {
    const std::filesystem::path cfg = resolve_path(launch_dir, c.config().empty() ? std::string("x") : c.config());
    s.env[kLatencyFileEnv] = (cfg.parent_path() / "latency.json").string();
  }
  return s;
}

std::vector<ChildSpec> processes_for(const config::LaunchFile& l, const std::string& launch_dir) {
  std::vector<ChildSpec> out;
  std::map<std::string, size_t> at;  // process name -> its spec in out
  std::map<std::string, uint32_t> priority;
  for (const auto& c : l.component()) {
    ChildSpec one = child_for(l, c, launch_dir);
    if (c.process().empty()) {
      out.push_back(std::move(one));
      continue;
    }
    auto it = at.find(c.process());
    if (it == at.end()) {
      ChildSpec g;
      g.name = c.process();
      g.argv = {self_exe(), "group", "--name", c.process()};
      it = at.emplace(c.process(), out.size()).first;
      out.push_back(std::move(g));
    }
    ChildSpec& g = out[it->second];
    g.argv.push_back("--member");
    g.argv.push_back(one.name + "," + c.kind() + "," + resolve_path(launch_dir, c.config()));
    for (const auto& a : c.args()) g.argv.push_back(substitute_dirname(a, launch_dir));
    g.members.push_back(one.name);
    g.kinds.push_back(c.kind());
    if (is_plant_kind(c.kind())) g.health_key = one.name;
    // The most urgent member's real-time settings are the process's (its one thread runs them all).
    const config::RealtimeSettings rt = effective_realtime(l, c);
    if (g.members.size() == 1 || rt.fifo_priority() > priority[g.name]) {
      priority[g.name] = rt.fifo_priority();
      if (one.env.count(kRealtimeEnv)) g.env[kRealtimeEnv] = one.env[kRealtimeEnv];
      else g.env.erase(kRealtimeEnv);
      g.realtime_note = one.realtime_note;
    }
    if (one.env.count(kLatencyFileEnv)) g.env[kLatencyFileEnv] = one.env[kLatencyFileEnv];
  }
  return out;
}

std::map<std::string, std::string> launch_env(const config::DdsConfig& dds) {
  std::map<std::string, std::string> env = {{"CYCLONEDDS_URI", cyclone_xml(dds)},
                                            {"FORESIGHT_DOMAIN_ID", std::to_string(dds.domain_id())}};
  // Each child adds its own identity's <Security> element (runtime.cpp).
  if (!dds.security_dir().empty()) env["FORESIGHT_SECURITY_DIR"] = std::filesystem::absolute(dds.security_dir()).string();
  return env;
}

namespace {
// The launch file's DDS settings; a relative security folder is the launch file's, as its other paths are.
config::DdsConfig resolved_dds(const config::DdsConfig& in, const std::string& launch_dir) {
  config::DdsConfig dds = in;
  if (!dds.security_dir().empty() && std::filesystem::path(dds.security_dir()).is_relative())
    dds.set_security_dir((std::filesystem::path(launch_dir) / dds.security_dir()).string());
  return dds;
}

// Starts every component of a launch, saying so with its command line.
void start_components(ProcessGroup& group, const config::LaunchFile& launch, const std::string& launch_dir) {
  for (const ChildSpec& s : processes_for(launch, launch_dir)) {
    std::string what = s.realtime_note;
    if (s.members.size() > 1 || s.members.front() != s.name) {
      std::string m;
      for (const auto& n : s.members) m += (m.empty() ? "" : ", ") + n;
      what = "composed: " + m + "; " + what;
    }
    std::fprintf(stderr, "launch: starting %s (%s):", s.name.c_str(), what.c_str());
    for (const auto& a : s.argv) std::fprintf(stderr, " %s", a.c_str());
    std::fprintf(stderr, "\n");
    group.start(s);
  }
}

// Waits for the group to end and says how each child ended; the launch's exit code.
int finish_components(ProcessGroup& group, double timeout_s) {
  const bool ok = group.wait_all(timeout_s);
  for (const auto& r : group.results())
    std::fprintf(stderr, "launch: %s exited %s %d (CPU %.2f s, %llu context switches%s)\n", r.name.c_str(),
                 r.signal ? "by signal" : "with code", r.signal ? r.signal : r.exit_code, r.cpu_s,
                 static_cast<unsigned long long>(r.context_switches),
                 r.restarts > 0 ? (", after " + std::to_string(r.restarts) + " restarts").c_str() : "");
  return ok ? 0 : 1;
}

// HostWatch's mark of a component whose writer vanished before it finished.
constexpr int kGone = 100;

const char* state_name(int s) {
  if (s == kGone) return "gone (its process or host stopped)";
  switch (static_cast<LifeState>(s)) {
    case LifeState::kStarting: return "starting";
    case LifeState::kReady: return "ready";
    case LifeState::kRunning: return "running";
    case LifeState::kFinished: return "finished";
    case LifeState::kFailed: return "failed";
  }
  return "in an unknown state";
}

}  // namespace

int run_launch(const config::LaunchFile& launch, const std::string& launch_dir) {
  install_stop_handlers();
  ProcessGroup group(launch_env(resolved_dds(launch.dds(), launch_dir)));
  start_components(group, launch, launch_dir);
  // The status lines read every component's Health (a participant without identity cannot join a
  // secured domain: there the lines say only what the processes do).
  std::unique_ptr<HostWatch> watch;
  if (launch.dds().security_dir().empty()) {
    watch = std::make_unique<HostWatch>(launch.dds(), "", component_hosts(launch));
    group.set_health_source([w = watch.get()](const std::string& c) { return w->state_of(c); });
  }
  group.show_status(true);
  return finish_components(group, launch.timeout_s());
}

struct HostWatch::Dds {
  explicit Dds(const config::DdsConfig& d)
      : participant(d.domain_id(), cyclone_xml(d)), topic(participant), reader(participant, topic), ws(participant) {
    ws.attach(reader);
  }
  dds::Participant participant;
  dds::Topic<foresight_msg_Health> topic;
  dds::Reader<foresight_msg_Health> reader;
  dds::WaitSet ws;
};

HostWatch::HostWatch(const config::DdsConfig& dds, std::string host, std::map<std::string, std::string> hosts)
    : host_(std::move(host)), hosts_(std::move(hosts)), dds_(std::make_unique<Dds>(dds)) {
  thread_ = std::thread([this] { run(); });
}

HostWatch::~HostWatch() {
  done_.store(true);
  dds_->ws.stop();
  thread_.join();
}

void HostWatch::run() {
  while (!done_.load()) {
    dds_->ws.wait(DDS_MSECS(200));
    dds_->reader.take_each_with_info([this](const foresight_msg_Health& h, const dds_sample_info_t& info) {
      // Key fields, set in invalid samples too. With several arms the launch file names a
      // component ROLE@R: Health's component is the role, its robot_id R.
      std::string name = h.component;
      if (const std::string arm = arm_component_name(name, h.robot_id); hosts_.count(arm)) name = arm;
      const auto it = hosts_.find(name);
      if (it != hosts_.end() && it->second == host_) {
        // This host's own: its log and status lines say enough; the state feeds the status lines.
        std::lock_guard<std::mutex> lock(mu_);
        const auto seen = own_.find(name);
        if (info.valid_data) {
          own_[name] = h.state;
          lapsed_since_.erase(name);  // back (or never gone): a busy host's lapse is no news
        } else if (info.instance_state != DDS_IST_ALIVE && seen != own_.end() &&
                   seen->second < static_cast<int>(LifeState::kFinished)) {
          lapsed_since_.emplace(name, steady_now_ns());  // its writer lost its liveliness (or left) before it finished
        }
        return;
      }
      const std::string where = it == hosts_.end() ? std::string("not in the launch file") : "on host " + it->second;
      std::lock_guard<std::mutex> lock(mu_);
      const auto seen = state_.find(name);
      if (!info.valid_data) {
        // Its writer is gone. After FINISHED or FAILED that is the normal end; before, the process
        // or its host stopped without a word (found when its participant's lease runs out).
        if (info.instance_state == DDS_IST_ALIVE || seen == state_.end() ||
            seen->second >= static_cast<int>(LifeState::kFinished))
          return;
        lapsed_since_.emplace(name, steady_now_ns());  // gone once the lapse outlasts the grace (below)
        return;
      }
      lapsed_since_.erase(name);  // back within the grace: no news
      if (seen != state_.end() && seen->second == h.state) return;
      if (seen == state_.end())
        std::fprintf(stderr, "launch[%s]: %s (%s) appeared on DDS domain: %s\n", host_.c_str(), name.c_str(),
                     where.c_str(), state_name(h.state));
      else
        std::fprintf(stderr, "launch[%s]: %s (%s) is %s\n", host_.c_str(), name.c_str(), where.c_str(),
                     state_name(h.state));
      state_[name] = h.state;
    });
    // Another host's component whose Health writer stayed silent past the grace: gone.
    std::lock_guard<std::mutex> lock(mu_);
    const int64_t now = steady_now_ns();
    for (auto it = lapsed_since_.begin(); it != lapsed_since_.end();) {
      const auto st = state_.find(it->first);
      if (own_.count(it->first) || st == state_.end() || now - it->second <= int64_t{kLapseGraceMs} * 1000000) {
        ++it;
        continue;
      }
      const auto h = hosts_.find(it->first);
      const std::string where = h == hosts_.end() ? std::string("not in the launch file") : "on host " + h->second;
      std::fprintf(stderr, "launch[%s]: %s (%s) is gone: its Health writer has been silent for %d ms while %s (its "
                   "process or host stopped, or the link is down)\n",
                   host_.c_str(), it->first.c_str(), where.c_str(), dds::kLivelinessLeaseMs + kLapseGraceMs,
                   state_name(st->second));
      st->second = kGone;
      it = lapsed_since_.erase(it);
    }
  }
}

int HostWatch::state_of(const std::string& component) const {
  std::lock_guard<std::mutex> lock(mu_);
  const auto lapse = lapsed_since_.find(component);
  if (lapse != lapsed_since_.end() && own_.count(component) && steady_now_ns() - lapse->second > int64_t{kLapseGraceMs} * 1000000)
    return kNotAlive;
  for (const auto* m : {&own_, &state_}) {
    const auto it = m->find(component);
    if (it != m->end()) return it->second == kGone ? kNotAlive : it->second;
  }
  return -1;
}

std::string HostWatch::summary() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::string out;
  for (const auto& [name, host] : hosts_) {
    if (host == host_) continue;
    const auto it = state_.find(name);
    out += "launch[" + host_ + "]: " + name + " on host " + host + ": " +
           (it == state_.end() ? std::string("never seen") : std::string("last seen ") + state_name(it->second)) + "\n";
  }
  return out;
}

int run_launch_host(const config::LaunchFile& launch, const std::string& launch_dir, const std::string& host) {
  install_stop_handlers();
  const config::LaunchFile mine = launch_for_host(launch, host);
  std::fprintf(stderr, "launch[%s]: %d of the file's %d components here; DDS domain %u on %s\n", host.c_str(),
               mine.component_size(), launch.component_size(), mine.dds().domain_id(),
               mine.dds().interfaces().empty() ? "lo" : mine.dds().interfaces(0).c_str());
  ProcessGroup group(launch_env(resolved_dds(mine.dds(), launch_dir)));
  start_components(group, mine, launch_dir);
  HostWatch watch(mine.dds(), host, component_hosts(launch));
  if (mine.dds().security_dir().empty())
    group.set_health_source([w = &watch](const std::string& c) { return w->state_of(c); });
  group.show_status(true);
  const int rc = finish_components(group, launch.timeout_s());
  std::fprintf(stderr, "%s", watch.summary().c_str());
  return rc;
}

}  // namespace foresight
