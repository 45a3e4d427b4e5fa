#include "launcher.h"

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

ProcessGroup::ProcessGroup(std::map<std::string, std::string> env) : env_(std::move(env)) {}

ProcessGroup::~ProcessGroup() {
  if (running() > 0) terminate_all(1.0);
}

void ProcessGroup::start(const ChildSpec& spec) {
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
    for (const auto& [k, v] : env_) setenv(k.c_str(), v.c_str(), 1);
    for (const auto& [k, v] : spec.env) setenv(k.c_str(), v.c_str(), 1);
    std::vector<char*> args;
    for (const auto& a : spec.argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    std::fprintf(stderr, "exec %s failed: %s\n", args[0], std::strerror(errno));
    _exit(127);
  }
  close(fds[1]);
  fcntl(fds[0], F_SETFL, O_NONBLOCK);
  children_.push_back({spec, pid, fds[0], "", false});
}

int ProcessGroup::running() const {
  int n = 0;
  for (const auto& c : children_) n += !c.done;
  return n;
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
          std::fprintf(stderr, "[%s] %s\n", c.spec.name.c_str(), c.partial.substr(0, pos).c_str());
          c.partial.erase(0, pos + 1);
        }
        continue;
      }
      if (n == 0) {  // end of file: the child closed its output
        if (!c.partial.empty()) std::fprintf(stderr, "[%s] %s\n", c.spec.name.c_str(), c.partial.c_str());
        c.partial.clear();
        close(c.out_fd);
        c.out_fd = -1;
      }
      break;
    }
  }
}

void ProcessGroup::reap() {
  for (auto& c : children_) {
    if (c.done) continue;
    int status = 0;
    rusage ru{};
    const pid_t r = wait4(c.pid, &status, WNOHANG, &ru);
    if (r != c.pid) continue;
    c.done = true;
    ChildResult res;
    res.name = c.spec.name;
    res.required = c.spec.required;
    if (WIFEXITED(status)) res.exit_code = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) res.signal = WTERMSIG(status);
    res.cpu_s = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
                1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
    res.context_switches = static_cast<uint64_t>(ru.ru_nvcsw + ru.ru_nivcsw);
    results_.push_back(res);
  }
}

bool ProcessGroup::wait_all(double timeout_s) {
  const int64_t deadline = steady_now_ns() + static_cast<int64_t>(timeout_s * 1e9);
  bool ok = true;
  bool stopping = false;
  while (running() > 0) {
    pump(100);
    reap();
    for (const auto& r : results_) {
      if (r.required && r.exit_code != 0 && !stopping) {
        std::fprintf(stderr, "launch: %s failed (%s %d); stopping the others\n", r.name.c_str(),
                     r.signal ? "signal" : "exit code", r.signal ? r.signal : r.exit_code);
        ok = false;
        stopping = true;
        terminate_all();
      }
    }
    if (!stopping && stop_requested()) {
      std::fprintf(stderr, "launch: stop requested; stopping every component\n");
      ok = false;
      stopping = true;
      terminate_all();
    }
    if (!stopping && steady_now_ns() > deadline) {
      std::fprintf(stderr, "launch: timeout after %.0f s; stopping every component\n", timeout_s);
      ok = false;
      stopping = true;
      terminate_all();
    }
  }
  for (int i = 0; i < 5; ++i) pump(10);  // last lines
  for (const auto& r : results_)
    if (r.required && r.exit_code != 0) ok = false;
  return ok;
}

void ProcessGroup::terminate_all(double grace_s) {
  for (auto& c : children_)
    if (!c.done) kill(c.pid, SIGTERM);
  const int64_t deadline = steady_now_ns() + static_cast<int64_t>(grace_s * 1e9);
  while (running() > 0 && steady_now_ns() < deadline) {
    pump(50);
    reap();
  }
  for (auto& c : children_)
    if (!c.done) kill(c.pid, SIGKILL);
  while (running() > 0) {
    pump(20);
    reap();
  }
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
  s.required = true;
  s.argv = {self_exe(), c.kind()};
  if (!c.config().empty()) {
    s.argv.push_back("--config");
    s.argv.push_back(resolve_path(launch_dir, c.config()));
  }
  s.argv.push_back("--name");
  s.argv.push_back(s.name);
  for (const auto& a : c.args()) s.argv.push_back(a);
  return s;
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
  for (const auto& c : launch.component()) {
    const ChildSpec s = child_for(launch, c, launch_dir);
    std::fprintf(stderr, "launch: starting %s (%s):", s.name.c_str(), describe(effective_realtime(launch, c)).c_str());
    for (const auto& a : s.argv) std::fprintf(stderr, " %s", a.c_str());
    std::fprintf(stderr, "\n");
    group.start(s);
  }
}

// Waits for the group to end and says how each child ended; the launch's exit code.
int finish_components(ProcessGroup& group, double timeout_s) {
  const bool ok = group.wait_all(timeout_s);
  for (const auto& r : group.results())
    std::fprintf(stderr, "launch: %s exited %s %d (CPU %.2f s, %llu context switches)\n", r.name.c_str(),
                 r.signal ? "by signal" : "with code", r.signal ? r.signal : r.exit_code, r.cpu_s,
                 static_cast<unsigned long long>(r.context_switches));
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
      const std::string name = h.component;  // a key field: set in invalid samples too
      const auto it = hosts_.find(name);
      if (it != hosts_.end() && it->second == host_) return;  // this host's own: its log says enough
      const std::string where = it == hosts_.end() ? std::string("not in the launch file") : "on host " + it->second;
      std::lock_guard<std::mutex> lock(mu_);
      const auto seen = state_.find(name);
      if (!info.valid_data) {
        // Its writer is gone. After FINISHED or FAILED that is the normal end; before, the process
        // or its host stopped without a word (found when its participant's lease runs out).
        if (info.instance_state == DDS_IST_ALIVE || seen == state_.end() ||
            seen->second >= static_cast<int>(LifeState::kFinished))
          return;
        std::fprintf(stderr, "launch[%s]: %s (%s) is gone: its Health writer vanished while %s (its process or "
                     "host stopped; found within the %d s lease)\n",
                     host_.c_str(), name.c_str(), where.c_str(), state_name(seen->second), kLeaseDurationS);
        state_[name] = kGone;
        return;
      }
      if (seen != state_.end() && seen->second == h.state) return;
      if (seen == state_.end())
        std::fprintf(stderr, "launch[%s]: %s (%s) appeared on DDS domain: %s\n", host_.c_str(), name.c_str(),
                     where.c_str(), state_name(h.state));
      else
        std::fprintf(stderr, "launch[%s]: %s (%s) is %s\n", host_.c_str(), name.c_str(), where.c_str(),
                     state_name(h.state));
      state_[name] = h.state;
    });
  }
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
  // After the children are forked: no DDS threads exist while they are.
  HostWatch watch(mine.dds(), host, component_hosts(launch));
  const int rc = finish_components(group, launch.timeout_s());
  std::fprintf(stderr, "%s", watch.summary().c_str());
  return rc;
}

}  // namespace foresight
