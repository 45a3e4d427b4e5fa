// DDS Security for a Foresight domain (docs/design.md §1.4): a certificate authority, one identity per
// component, a governance document (every topic encrypted and access-controlled, no unauthenticated
// participant) and permissions that say which component may write and read which topic, all signed
// by the authority. Cyclone's own security plugins (authentication, access control, cryptography)
// enforce them; OpenSSL makes the keys, certificates and S/MIME signatures.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace foresight::security {

// What one identity may do besides Health (which every identity writes and reads): topic short
// names ("joint_state") it may publish and subscribe.
struct Grant {
  std::string identity;
  std::vector<std::string> publish, subscribe;
};

// What `foresight security init` makes.
struct InitOptions {
  std::string dir;                            // output folder (created; must not hold an authority yet)
  std::string ca_dir;                         // folder of the authority's private key (created; never
                                              // copied to another machine); empty: "<dir>.ca" beside dir
  std::vector<Grant> grants;                  // the policy, one grant per identity (the program derives it
                                              // from its component kinds' ports: apps/component_kinds.h)
  std::vector<std::string> extra_identities;  // further identities, allowed Health only
  uint32_t domain_max = 230;                  // the grants cover domains 0..domain_max (Cyclone: at most 230)
  int validity_days = 3650;                   // certificates and grants, days from now
};

// Writes DIR/ca_cert.pem, DIR/governance.{xml,p7s}, DIR/permissions.{xml,p7s},
// DIR/identities/<name>/{cert,key}.pem and the authority's key CA_DIR/ca_key.pem (not in DIR: it
// signs identities and permissions and stays on the machine that made them); returns how many
// identities it made. Throws std::runtime_error naming the file or step that failed.
size_t init(const InitOptions& o);

// The folder `ca_dir` of InitOptions resolves to for `dir` ("<dir>.ca" when empty).
std::string ca_dir_for(const std::string& dir, const std::string& ca_dir);

// Copies into `out` (created; must not exist or be empty) what one host needs of init's folder
// `dir`: the authority's certificate, the signed governance and permissions, and the identities
// named (each its certificate and its own private key), nothing else. Returns the files copied;
// throws naming an identity `dir` does not have, or a file that could not be copied.
size_t export_host(const std::string& dir, const std::vector<std::string>& identities, const std::string& out);

// The Cyclone <Security> element that makes participant `identity` use the files of `dir`; throws
// std::runtime_error naming the missing file (an identity init did not make, say).
std::string cyclone_security_element(const std::string& dir, const std::string& identity);

// `xml` (a Cyclone configuration with one <Domain>) with that <Security> element inside its Domain.
std::string with_security(const std::string& xml, const std::string& dir, const std::string& identity);

// Folder holding Cyclone's security plugins (libdds_security_auth.so, ...), found beside the
// libddsc this program runs with; throws if they are not installed.
std::string plugin_dir();

}  // namespace foresight::security

namespace foresight::security {

// Checks, before any participant is made, what Cyclone would refuse with only "Error": the
// governance and permissions documents' signatures against ca_cert.pem (a document edited after
// init), identity `identity`'s certificate against it and its key against the certificate, and a
// grant for its subject in the permissions. Throws std::runtime_error naming the file, what is
// wrong and what to do.
void verify_folder(const std::string& dir, const std::string& identity);

}  // namespace foresight::security
