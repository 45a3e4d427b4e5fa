// `foresight security init DIR` and `foresight security export DIR OUT`: the files DDS Security
// needs for a Foresight domain (components/security/security.h), and the part of them one host
// needs; a launch file or `foresight run --security DIR` turns it on.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "cli.h"
#include "commands.h"
#include "component_kinds.h"
#include "config.h"
#include "launch_config.h"
#include "runtime.h"
#include "security.h"

namespace foresight::cmd {

int security(int argc, char** argv) {
  CLI::App app{"DDS Security for a Foresight domain: a certificate authority, one identity per component, a governance "
               "document (every topic encrypted and access-controlled) and signed permissions."};
  app.require_subcommand(1);
  security::InitOptions o;
  o.grants = security_grants();  // from the component kinds' ports
  CLI::App* init = app.add_subcommand(
      "init", "make DIR/ca_cert.pem, identities/<component>/, governance.p7s, permissions.p7s, and the authority's key "
              "in DIR.ca/ca_key.pem (or --ca-dir), which stays on this machine");
  init->add_option("dir", o.dir, "output folder (must not hold an authority yet)")->required();
  init->add_option("--ca-dir", o.ca_dir, "folder for the authority's private key (default: DIR.ca; not inside DIR)");
  init->add_option("--identity", o.extra_identities, "a further identity (allowed Health only), repeatable");
  init->add_option("--days", o.validity_days, "validity of certificates and grants, days")->capture_default_str();
  std::string ex_dir, ex_out, ex_launch, ex_host;
  std::vector<std::string> ex_ids;
  CLI::App* exp = app.add_subcommand(
      "export", "copy into OUT what one host needs of DIR: the authority's certificate, the signed documents and its own "
                "identities (no other private key)");
  exp->add_option("dir", ex_dir, "folder `foresight security init` made")->required();
  exp->add_option("out", ex_out, "the host's folder (created; must be new or empty)")->required();
  exp->add_option("--identity", ex_ids, "an identity the host runs (a component's Health key: plant, controller, ...), repeatable");
  exp->add_option("--launch", ex_launch, "take the identities of the components a launch file puts on --host");
  exp->add_option("--host", ex_host, "with --launch: the host (its `host { name }`)");
  app.footer(
      "Who may do what (permissions.xml): only the controller writes joint torque commands, only the plant or gateway "
      "joint state; each component reads its inputs; the recorder and run's monitor read every topic. Turn security on "
      "with `dds { security_dir: \"DIR\" }` in a launch file or `foresight run --security DIR`. Over several machines, "
      "give each the folder `foresight security export DIR OUT --launch FILE --host NAME` makes.");
  CLI11_PARSE(app, argc, argv);
  try {
    if (*init) {
      const size_t identities = security::init(o);
      std::fprintf(stderr,
                   "foresight security: authority, %zu identities, governance and permissions in %s; the authority's key "
                   "in %s (keep it on this machine)\n",
                   identities, o.dir.c_str(), security::ca_dir_for(o.dir, o.ca_dir).c_str());
      return 0;
    }
    if (!ex_launch.empty()) {
      if (ex_host.empty()) throw std::runtime_error("--launch needs --host");
      const auto l = load_config(ex_launch, default_launch());
      const config::LaunchFile host_part = launch_for_host(l, ex_host);
      for (const auto& c : host_part.component()) {
        const ComponentKind* k = find_component_kind(c.kind());
        if (k == nullptr || !k->has_health) continue;
        if (std::find(ex_ids.begin(), ex_ids.end(), k->health_key) == ex_ids.end()) ex_ids.push_back(k->health_key);
      }
    } else if (!ex_host.empty()) {
      throw std::runtime_error("--host needs --launch");
    }
    const size_t n = security::export_host(ex_dir, ex_ids, ex_out);
    std::string ids;
    for (const auto& i : ex_ids) ids += (ids.empty() ? "" : ", ") + i;
    std::fprintf(stderr, "foresight security: %zu files for identities %s in %s\n", n, ids.c_str(), ex_out.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "foresight security: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace foresight::cmd
