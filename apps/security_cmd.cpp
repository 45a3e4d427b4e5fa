// `foresight security init DIR`: the files DDS Security needs for a Foresight domain
// (components/security/security.h); a launch file or `foresight run --security DIR` turns it on.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <stdexcept>

#include "commands.h"
#include "component_kinds.h"
#include "security.h"

namespace foresight::cmd {

int security(int argc, char** argv) {
  CLI::App app{"DDS Security for a Foresight domain: a certificate authority, one identity per component, a governance "
               "document (every topic encrypted and access-controlled) and signed permissions."};
  app.require_subcommand(1);
  security::InitOptions o;
  o.grants = security_grants();  // from the component kinds' ports
  CLI::App* init = app.add_subcommand("init", "make DIR/ca_cert.pem, identities/<component>/, governance.p7s, permissions.p7s");
  init->add_option("dir", o.dir, "output folder (must not hold an authority yet)")->required();
  init->add_option("--identity", o.extra_identities, "a further identity (allowed Health only), repeatable");
  init->add_option("--days", o.validity_days, "validity of certificates and grants, days")->capture_default_str();
  app.footer(
      "Who may do what (permissions.xml): only the controller writes joint torque commands, only the plant or gateway "
      "joint state; each component reads its inputs; the recorder and run's monitor read every topic. Turn security on "
      "with `dds { security_dir: \"DIR\" }` in a launch file or `foresight run --security DIR`.");
  CLI11_PARSE(app, argc, argv);
  size_t identities = 0;
  try {
    identities = security::init(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "foresight security: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "foresight security: authority, %zu identities, governance and permissions in %s\n", identities,
               o.dir.c_str());
  return 0;
}

}  // namespace foresight::cmd
