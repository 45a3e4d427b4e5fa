#include "security.h"

#include <dds/dds.h>
#include <dlfcn.h>
#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>

namespace foresight::security {

namespace fs = std::filesystem;

namespace {

// The one organisation every certificate names; subjects are "CN=<identity>,O=Foresight".
constexpr const char* kOrg = "Foresight";

[[noreturn]] void fail(const std::string& what) {
  std::string detail;
  if (const unsigned long e = ERR_get_error()) {
    char buf[256];
    ERR_error_string_n(e, buf, sizeof buf);
    detail = std::string(": ") + buf;
  }
  throw std::runtime_error("security: " + what + detail);
}

struct KeyFree {
  void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); }
};
struct CertFree {
  void operator()(X509* c) const { X509_free(c); }
};
struct BioFree {
  void operator()(BIO* b) const { BIO_free(b); }
};
struct Pkcs7Free {
  void operator()(PKCS7* p) const { PKCS7_free(p); }
};
using Key = std::unique_ptr<EVP_PKEY, KeyFree>;
using Cert = std::unique_ptr<X509, CertFree>;

Key make_key() {
  Key k(EVP_EC_gen("prime256v1"));
  if (!k) fail("making a P-256 key");
  return k;
}

// A certificate for `cn` valid for `days`, signed by (issuer, issuer_key), or self-signed when
// issuer is null; an authority (CA:TRUE) when ca.
Cert make_cert(const std::string& cn, EVP_PKEY* key, X509* issuer, EVP_PKEY* issuer_key, long serial, int days, bool ca) {
  Cert c(X509_new());
  if (!c) fail("X509_new");
  X509_set_version(c.get(), 2);
  ASN1_INTEGER_set(X509_get_serialNumber(c.get()), serial);
  X509_gmtime_adj(X509_getm_notBefore(c.get()), -24L * 3600);  // a day back: clocks of two machines differ
  X509_gmtime_adj(X509_getm_notAfter(c.get()), static_cast<long>(days) * 24 * 3600);
  X509_NAME* name = X509_get_subject_name(c.get());
  X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_ASC, reinterpret_cast<const unsigned char*>(cn.c_str()), -1, -1, 0);
  X509_NAME_add_entry_by_txt(name, "O", MBSTRING_ASC, reinterpret_cast<const unsigned char*>(kOrg), -1, -1, 0);
  X509_set_issuer_name(c.get(), issuer ? X509_get_subject_name(issuer) : name);
  X509_set_pubkey(c.get(), key);
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer ? issuer : c.get(), c.get(), nullptr, nullptr, 0);
  X509_EXTENSION* bc = X509V3_EXT_conf_nid(nullptr, &ctx, NID_basic_constraints, ca ? "critical,CA:TRUE" : "CA:FALSE");
  if (!bc) fail("basic constraints of " + cn);
  X509_add_ext(c.get(), bc, -1);
  X509_EXTENSION_free(bc);
  if (!X509_sign(c.get(), issuer_key ? issuer_key : key, EVP_sha256())) fail("signing the certificate of " + cn);
  return c;
}

void write_key(const fs::path& p, EVP_PKEY* k) {
  FILE* f = std::fopen(p.c_str(), "w");
  if (!f) throw std::runtime_error("security: cannot write " + p.string());
  const bool ok = PEM_write_PrivateKey(f, k, nullptr, nullptr, 0, nullptr, nullptr) == 1;
  std::fclose(f);
  if (!ok) fail("writing " + p.string());
  fs::permissions(p, fs::perms::owner_read | fs::perms::owner_write);  // a private key stays private
}

void write_cert(const fs::path& p, X509* c) {
  FILE* f = std::fopen(p.c_str(), "w");
  if (!f) throw std::runtime_error("security: cannot write " + p.string());
  const bool ok = PEM_write_X509(f, c) == 1;
  std::fclose(f);
  if (!ok) fail("writing " + p.string());
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
  if (!f) throw std::runtime_error("security: cannot write " + p.string());
}

// S/MIME (clear-signed, text) signature of `text` by the authority, as `openssl smime -sign -text`
// makes and Cyclone's access control plugin reads.
void write_signed(const fs::path& p, const std::string& text, X509* ca, EVP_PKEY* ca_key) {
  std::unique_ptr<BIO, BioFree> in(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
  const int flags = PKCS7_DETACHED | PKCS7_TEXT | PKCS7_STREAM;
  std::unique_ptr<PKCS7, Pkcs7Free> p7(PKCS7_sign(ca, ca_key, nullptr, in.get(), flags));
  if (!p7) fail("signing " + p.string());
  std::unique_ptr<BIO, BioFree> out(BIO_new_file(p.c_str(), "w"));
  if (!out) throw std::runtime_error("security: cannot write " + p.string());
  if (SMIME_write_PKCS7(out.get(), p7.get(), in.get(), flags) != 1) fail("writing " + p.string());
}

std::string iso_time(std::time_t t) {
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%S", std::gmtime(&t));
  return b;
}

std::string domains_xml(uint32_t max) {
  return "<domains><id_range><min>0</min><max>" + std::to_string(max) + "</max></id_range></domains>";
}

std::string governance_xml(uint32_t domain_max) {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd\">\n"
    << "  <domain_access_rules>\n    <domain_rule>\n      " << domains_xml(domain_max) << "\n"
    << "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
    << "      <enable_join_access_control>true</enable_join_access_control>\n"
    << "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
    << "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
    << "      <rtps_protection_kind>NONE</rtps_protection_kind>\n"
    << "      <topic_access_rules>\n        <topic_rule>\n"
    << "          <topic_expression>*</topic_expression>\n"
    << "          <enable_discovery_protection>true</enable_discovery_protection>\n"
    << "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
    << "          <enable_read_access_control>true</enable_read_access_control>\n"
    << "          <enable_write_access_control>true</enable_write_access_control>\n"
    << "          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>\n"
    << "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
    << "        </topic_rule>\n      </topic_access_rules>\n    </domain_rule>\n  </domain_access_rules>\n</dds>\n";
  return x.str();
}

// <publish> or <subscribe> of the topics (short names) plus Health. The partition is named
// explicitly: Foresight uses the default partition, "", which a rule without <partitions> does not
// cover in Cyclone's access control.
std::string topics_xml(const char* tag, const std::vector<std::string>& topics) {
  std::ostringstream x;
  x << "          <" << tag << ">\n            <topics>\n              <topic>foresight/health</topic>\n";
  for (const auto& t : topics) x << "              <topic>foresight/" << t << "</topic>\n";
  x << "            </topics>\n            <partitions><partition></partition></partitions>\n          </" << tag << ">\n";
  return x.str();
}

std::string permissions_xml(const std::vector<Grant>& grants, uint32_t domain_max, int days) {
  const std::time_t now = std::time(nullptr);
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd\">\n"
    << "  <permissions>\n";
  for (const Grant& g : grants) {
    x << "    <grant name=\"" << g.identity << "\">\n"
      << "      <subject_name>CN=" << g.identity << ",O=" << kOrg << "</subject_name>\n"
      << "      <validity><not_before>" << iso_time(now - 24 * 3600) << "</not_before><not_after>"
      << iso_time(now + static_cast<std::time_t>(days) * 24 * 3600) << "</not_after></validity>\n"
      << "      <allow_rule>\n        " << domains_xml(domain_max) << "\n"
      << topics_xml("publish", g.publish) << topics_xml("subscribe", g.subscribe) << "      </allow_rule>\n"
      << "      <default>DENY</default>\n    </grant>\n";
  }
  x << "  </permissions>\n</dds>\n";
  return x.str();
}

// Whether `inner` is `outer` or inside it.
bool within(const fs::path& inner, const fs::path& outer) {
  const fs::path rel = inner.lexically_normal().lexically_relative(outer.lexically_normal());
  return !rel.empty() && *rel.begin() != "..";
}

}  // namespace

std::string ca_dir_for(const std::string& dir, const std::string& ca_dir) {
  if (!ca_dir.empty()) return ca_dir;
  fs::path d = fs::path(dir).lexically_normal();
  if (d.filename().empty()) d = d.parent_path();  // "keys/" -> "keys"
  return d.string() + ".ca";
}

size_t init(const InitOptions& o) {
  if (o.dir.empty()) throw std::runtime_error("security init: no folder given");
  const fs::path dir = fs::absolute(o.dir);
  const fs::path ca_dir = fs::absolute(ca_dir_for(o.dir, o.ca_dir));
  if (fs::exists(dir / "ca_cert.pem"))
    throw std::runtime_error("security init: " + (dir / "ca_cert.pem").string() +
                             " exists: an authority is already there (remove the folder to make a new one)");
  if (fs::exists(ca_dir / "ca_key.pem"))
    throw std::runtime_error("security init: " + (ca_dir / "ca_key.pem").string() +
                             " exists: another authority's key is there (--ca-dir elsewhere, or remove it)");
  if (within(ca_dir, dir))
    throw std::runtime_error("security init: the authority's key folder " + ca_dir.string() +
                             " is inside the folder the hosts get (" + dir.string() + "): --ca-dir elsewhere");
  if (o.validity_days <= 0) throw std::runtime_error("security init: validity must be > 0 days");
  if (o.grants.empty()) throw std::runtime_error("security init: no grants given");
  std::vector<Grant> grants = o.grants;
  std::set<std::string> names;
  for (const auto& g : grants) names.insert(g.identity);
  for (const auto& n : o.extra_identities) {
    if (n.empty() || n.find_first_of(",=/<>&\"' ") != std::string::npos)
      throw std::runtime_error("security init: identity name '" + n + "' must be non-empty, without , = / < > & quotes or spaces");
    if (names.insert(n).second) grants.push_back({n, {}, {}});
  }
  fs::create_directories(dir / "identities");
  fs::create_directories(ca_dir);
  fs::permissions(ca_dir, fs::perms::owner_all, fs::perm_options::replace);

  const Key ca_key = make_key();
  const Cert ca = make_cert("Foresight CA", ca_key.get(), nullptr, nullptr, 1, o.validity_days, true);
  write_key(ca_dir / "ca_key.pem", ca_key.get());
  write_cert(dir / "ca_cert.pem", ca.get());
  long serial = 2;
  for (const auto& g : grants) {
    const fs::path d = dir / "identities" / g.identity;
    fs::create_directories(d);
    const Key k = make_key();
    const Cert c = make_cert(g.identity, k.get(), ca.get(), ca_key.get(), serial++, o.validity_days, false);
    write_key(d / "key.pem", k.get());
    write_cert(d / "cert.pem", c.get());
  }
  const std::string gov = governance_xml(o.domain_max), perm = permissions_xml(grants, o.domain_max, o.validity_days);
  write_text(dir / "governance.xml", gov);
  write_text(dir / "permissions.xml", perm);
  write_signed(dir / "governance.p7s", gov, ca.get(), ca_key.get());
  write_signed(dir / "permissions.p7s", perm, ca.get(), ca_key.get());
  return grants.size();
}

size_t export_host(const std::string& dir_in, const std::vector<std::string>& identities, const std::string& out_in) {
  const fs::path dir = fs::absolute(dir_in), out = fs::absolute(out_in);
  if (!fs::exists(dir / "ca_cert.pem"))
    throw std::runtime_error("security export: " + (dir / "ca_cert.pem").string() + " is missing (not a folder `foresight security init` made)");
  if (identities.empty()) throw std::runtime_error("security export: no identity named (--identity, or --launch with --host)");
  if (fs::exists(out) && !fs::is_empty(out)) throw std::runtime_error("security export: " + out.string() + " exists and is not empty");
  for (const auto& id : identities)
    if (!fs::exists(dir / "identities" / id / "key.pem"))
      throw std::runtime_error("security export: " + dir.string() + " has no identity '" + id + "'");
  size_t n = 0;
  auto copy = [&](const fs::path& from, const fs::path& to) {
    std::error_code ec;
    fs::create_directories(to.parent_path(), ec);
    fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec);
    if (ec) throw std::runtime_error("security export: " + from.string() + " -> " + to.string() + ": " + ec.message());
    ++n;
  };
  for (const char* f : {"ca_cert.pem", "governance.xml", "governance.p7s", "permissions.xml", "permissions.p7s"})
    if (fs::exists(dir / f)) copy(dir / f, out / f);
  for (const auto& id : identities) {
    copy(dir / "identities" / id / "cert.pem", out / "identities" / id / "cert.pem");
    copy(dir / "identities" / id / "key.pem", out / "identities" / id / "key.pem");
    fs::permissions(out / "identities" / id / "key.pem", fs::perms::owner_read | fs::perms::owner_write, fs::perm_options::replace);
  }
  return n;
}

std::string plugin_dir() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&dds_create_participant), &info) && info.dli_fname) {
    const fs::path lib = fs::path(info.dli_fname).parent_path();
    for (const fs::path& d : {lib / "libddsc0debian", lib})
      if (fs::exists(d / "libdds_security_auth.so")) return d.string();
  }
  for (const char* d : {"/usr/lib/x86_64-linux-gnu/libddsc0debian", "/usr/lib/aarch64-linux-gnu/libddsc0debian", "/usr/lib",
                        "/usr/local/lib"})
    if (fs::exists(fs::path(d) / "libdds_security_auth.so")) return d;
  throw std::runtime_error(
      "security: Cyclone's security plugins (libdds_security_auth.so) are not installed beside libddsc "
      "(Debian: package libddsc0debian)");
}

std::string cyclone_security_element(const std::string& dir_in, const std::string& identity) {
  const fs::path dir = fs::absolute(dir_in);
  const fs::path id = dir / "identities" / identity;
  for (const fs::path& f : {dir / "ca_cert.pem", dir / "governance.p7s", dir / "permissions.p7s", id / "cert.pem", id / "key.pem"})
    if (!fs::exists(f))
      throw std::runtime_error("security: " + f.string() + " is missing (make the folder with `foresight security init " +
                               dir.string() + (f.parent_path() == id ? " --identity " + identity : std::string()) + "`)");
  const std::string p = plugin_dir();
  auto lib = [&](const char* name, const char* init, const char* fini) {
    return "<Library path=\"" + p + "/" + name + "\" initFunction=\"" + init + "\" finalizeFunction=\"" + fini + "\"/>";
  };
  auto file = [](const fs::path& f) { return "file:" + f.string(); };
  return "<Security><Authentication>" + lib("libdds_security_auth.so", "init_authentication", "finalize_authentication") +
         "<IdentityCA>" + file(dir / "ca_cert.pem") + "</IdentityCA><IdentityCertificate>" + file(id / "cert.pem") +
         "</IdentityCertificate><PrivateKey>" + file(id / "key.pem") + "</PrivateKey></Authentication><AccessControl>" +
         lib("libdds_security_ac.so", "init_access_control", "finalize_access_control") + "<PermissionsCA>" +
         file(dir / "ca_cert.pem") + "</PermissionsCA><Governance>" + file(dir / "governance.p7s") +
         "</Governance><Permissions>" + file(dir / "permissions.p7s") + "</Permissions></AccessControl><Cryptographic>" +
         lib("libdds_security_crypto.so", "init_crypto", "finalize_crypto") + "</Cryptographic></Security>";
}

std::string with_security(const std::string& xml, const std::string& dir, const std::string& identity) {
  const size_t at = xml.rfind("</Domain>");
  if (at == std::string::npos) throw std::runtime_error("security: the Cyclone configuration has no <Domain> element");
  return xml.substr(0, at) + cyclone_security_element(dir, identity) + xml.substr(at);
}

}  // namespace foresight::security

namespace foresight::security {

namespace {

// A PEM certificate or key file, or a refusal naming it.
Cert read_cert(const fs::path& p) {
  std::unique_ptr<BIO, BioFree> b(BIO_new_file(p.c_str(), "r"));
  Cert c(b ? PEM_read_bio_X509(b.get(), nullptr, nullptr, nullptr) : nullptr);
  if (!c) throw std::runtime_error("security: " + p.string() + " is not a PEM certificate (damaged or replaced)");
  return c;
}

}  // namespace

void verify_folder(const std::string& dir_in, const std::string& identity) {
  const fs::path dir = fs::absolute(dir_in);
  cyclone_security_element(dir.string(), identity);  // every file there
  const std::string remake = "; make the folder again with `foresight security init` (or restore the file from it)";
  const Cert ca = read_cert(dir / "ca_cert.pem");
  std::unique_ptr<X509_STORE, decltype(&X509_STORE_free)> store(X509_STORE_new(), X509_STORE_free);
  X509_STORE_add_cert(store.get(), ca.get());
  std::string permissions;
  for (const char* doc : {"governance.p7s", "permissions.p7s"}) {
    const fs::path p = dir / doc;
    std::unique_ptr<BIO, BioFree> in(BIO_new_file(p.c_str(), "r"));
    BIO* content = nullptr;
    std::unique_ptr<PKCS7, Pkcs7Free> p7(in ? SMIME_read_PKCS7(in.get(), &content) : nullptr);
    std::unique_ptr<BIO, BioFree> content_owner(content);
    if (!p7 || !content) {
      ERR_clear_error();
      throw std::runtime_error("security: " + p.string() + " is not an S/MIME signed document (damaged or edited)" + remake);
    }
    std::unique_ptr<BIO, BioFree> out(BIO_new(BIO_s_mem()));
    const bool ok = PKCS7_verify(p7.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) == 1;
    ERR_clear_error();
    if (!ok)
      throw std::runtime_error("security: " + p.string() + ": its signature does not verify against " +
                               (dir / "ca_cert.pem").string() + " (the document was changed after it was signed, or "
                               "signed by another authority); every participant would be refused" + remake);
    if (std::string(doc) == "permissions.p7s") {
      char* data = nullptr;
      const long n = BIO_get_mem_data(out.get(), &data);
      permissions.assign(data, static_cast<size_t>(n));
    }
  }
  const fs::path id = dir / "identities" / identity;
  const Cert cert = read_cert(id / "cert.pem");
  std::unique_ptr<EVP_PKEY, KeyFree> ca_pub(X509_get_pubkey(ca.get()));
  if (X509_verify(cert.get(), ca_pub.get()) != 1) {
    ERR_clear_error();
    throw std::runtime_error("security: " + (id / "cert.pem").string() + " is not signed by " + (dir / "ca_cert.pem").string() +
                             " (an identity of another folder?)" + remake);
  }
  {
    std::unique_ptr<BIO, BioFree> b(BIO_new_file((id / "key.pem").c_str(), "r"));
    std::unique_ptr<EVP_PKEY, KeyFree> key(b ? PEM_read_bio_PrivateKey(b.get(), nullptr, nullptr, nullptr) : nullptr);
    const bool ok = key && X509_check_private_key(cert.get(), key.get()) == 1;
    ERR_clear_error();
    if (!ok)
      throw std::runtime_error("security: " + (id / "key.pem").string() + " is not the private key of " + (id / "cert.pem").string() + remake);
  }
  if (permissions.find("<subject_name>CN=" + identity + ",O=" + kOrg + "</subject_name>") == std::string::npos)
    throw std::runtime_error("security: " + (dir / "permissions.p7s").string() + " grants nothing to '" + identity +
                             "' (CN=" + identity + ",O=" + kOrg + "): it would be refused; make the folder with "
                             "`foresight security init` from this program, which grants every component");
}

}  // namespace foresight::security
