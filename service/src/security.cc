#include "service/security.h"

#include <fmt/core.h>
#include <fmt/ranges.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/fields.h"
#include "service/dds.h"

namespace service {
namespace {

namespace fs = std::filesystem;

// runs a command (every argument our own: paths and checked names), its output and status
struct ToolRun {
  int code = -1;
  std::string out;
};
ToolRun Run(const std::vector<std::string>& argv) {
  std::string cmd;
  for (const std::string& a : argv) {
    cmd += '\'';
    for (char c : a) cmd += c == '\'' ? std::string("'\\''") : std::string(1, c);
    cmd += "' ";
  }
  cmd += "2>&1";
  ToolRun r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 512> buf{};
  while (std::fgets(buf.data(), buf.size(), p) != nullptr) r.out += buf.data();
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

void Openssl(const std::vector<std::string>& args, const std::string& what) {
  std::vector<std::string> argv{"openssl"};
  argv.insert(argv.end(), args.begin(), args.end());
  const ToolRun r = Run(argv);
  if (r.code != 0)
    throw common::ConfigError(fmt::format("umv security init: openssl could not {} ({}): {}", what,
                                          r.code == 127 ? "is openssl installed? scripts/setup.sh "
                                                          "installs it"
                                                        : "exit " + std::to_string(r.code),
                                          r.out));
}

void CheckName(const std::string& name) {
  if (name.empty() || name.size() > 64 ||
      name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-") !=
          std::string::npos)
    throw common::ConfigError("umv security init: identity name '" + name +
                              "': use 1-64 letters, digits, '_' or '-'");
}

std::string Subject(const std::string& name) { return "/O=LineRides-CPU/CN=" + name; }

// the certificate's subject as Fast DDS compares it (RFC 2253)
std::string Rfc2253Subject(const std::string& cert) {
  const ToolRun r = Run({"openssl", "x509", "-in", cert, "-noout", "-subject", "-nameopt", "RFC2253"});
  if (r.code != 0) throw common::ConfigError(cert + ": not a PEM certificate (" + r.out + ")");
  std::string s = r.out.substr(r.out.find('=') + 1);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

std::string Topics(const std::vector<const char*>& topics) {
  std::string o;
  for (const char* t : topics) o += fmt::format("            <topic>{}</topic>\n", t);
  return o;
}

std::string Grant(const std::string& name, const std::string& subject, const std::vector<const char*>& publish,
                  const std::vector<const char*>& subscribe) {
  std::string o = fmt::format(
      "    <grant name=\"{}\">\n      <subject_name>{}</subject_name>\n"
      "      <validity><not_before>2000-01-01T00:00:00</not_before><not_after>2100-01-01T00:00:00</not_after></validity>\n"
      "      <allow_rule>\n        <domains><id_range><min>0</min><max>232</max></id_range></domains>\n",
      name, subject);
  if (!publish.empty()) o += "        <publish>\n          <topics>\n" + Topics(publish) + "          </topics>\n        </publish>\n";
  if (!subscribe.empty())
    o += "        <subscribe>\n          <topics>\n" + Topics(subscribe) + "          </topics>\n        </subscribe>\n";
  return o + "      </allow_rule>\n      <default>DENY</default>\n    </grant>\n";
}

const char* const kGovernanceXml = R"~(<?xml version="1.0" encoding="UTF-8"?>
<!-- LineRides-CPU service: only authenticated participants join; discovery, liveliness and
     every topic's data are encrypted; reading and writing need a grant (permissions). -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170801/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>232</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
)~";

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out.flush()) throw common::ConfigError(path.string() + ": cannot write");
}

// the service's identity and the named ones, each checked and named once
std::vector<std::string> IdentityNames(const SecurityInit& init) {
  std::vector<std::string> names{kServiceIdentity};
  for (const auto* list : {&init.clients, &init.observers})
    for (const std::string& n : *list) {
      CheckName(n);
      if (std::find(names.begin(), names.end(), n) != names.end())
        throw common::ConfigError("umv security init: identity '" + n + "' is named twice (the "
                                  "service's is 'service')");
      names.push_back(n);
    }
  if (init.clients.empty() && init.observers.empty())
    throw common::ConfigError("umv security init: give at least one --clients NAME (or --observers NAME)");
  return names;
}

// each identity's key and CA-signed certificate in tmp; returns their permission grants
std::string MakeIdentities(const SecurityInit& init, const std::vector<std::string>& names,
                           const fs::path& tmp, const std::string& ca_key,
                           const std::string& ca_crt) {
  const std::string days = std::to_string(init.days);
  std::string grants;
  for (const std::string& n : names) {
    const std::string key = (tmp / (n + ".key")).string(), csr = (tmp / (n + ".csr")).string(),
                      crt = (tmp / (n + ".crt")).string();
    Openssl({"ecparam", "-name", "prime256v1", "-genkey", "-noout", "-out", key}, "make the key of " + n);
    Openssl({"req", "-new", "-key", key, "-subj", Subject(n), "-out", csr}, "make the request of " + n);
    Openssl({"x509", "-req", "-in", csr, "-CA", ca_crt, "-CAkey", ca_key, "-CAcreateserial", "-days", days,
             "-sha256", "-out", crt},
            "sign the certificate of " + n);
    fs::remove(csr);
    const bool is_service = n == kServiceIdentity;
    const bool observer = std::find(init.observers.begin(), init.observers.end(), n) != init.observers.end();
    const std::vector<const char*> outputs{kStateTopic, kResultTopic, kStatusTopic};
    const std::vector<const char*> commands{kDriveTopic, kStuntTopic};
    grants += is_service ? Grant(n, Rfc2253Subject(crt), outputs, commands)
              : observer ? Grant(n, Rfc2253Subject(crt), {}, outputs)
                         : Grant(n, Rfc2253Subject(crt), commands, outputs);
  }
  return grants;
}

// what tmp holds moves into dir: keys 0600, the rest readable by all
void MoveIntoPlace(const fs::path& tmp, const fs::path& dir) {
  std::vector<fs::path> made;
  for (const auto& e : fs::directory_iterator(tmp)) made.push_back(e.path());
  for (const fs::path& f : made) {
    const bool secret = f.extension() == ".key";
    fs::permissions(f, secret ? fs::perms::owner_read | fs::perms::owner_write
                                     : fs::perms::owner_read | fs::perms::owner_write |
                                           fs::perms::group_read | fs::perms::others_read);
    fs::rename(f, dir / f.filename());
  }
}

}  // namespace

void InitSecurity(const SecurityInit& init, const std::function<void(const std::string&)>& say) {
  const std::vector<std::string> names = IdentityNames(init);
  const fs::path dir = fs::absolute(init.dir);
  fs::create_directories(dir);
  if (!init.force) {
    std::vector<std::string> keys{kCaKey};
    for (const std::string& n : names) keys.push_back(n + ".key");
    for (const std::string& k : keys)
      if (fs::exists(dir / k))
        throw common::ConfigError((dir / k).string() + " exists: umv security init never replaces keys; "
                                  "use another folder, or --force to make new ones (every identity "
                                  "of the folder changes)");
  }
  // everything is made in a temporary folder beside, then moved in
  const fs::path tmp = dir / fmt::format(".init-{}", ::getpid());
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  const mode_t old_umask = ::umask(077);  // keys are born 0600
  try {
    const std::string days = std::to_string(init.days);
    const std::string ca_key = (tmp / kCaKey).string(), ca_crt = (tmp / kCaCert).string();
    Openssl({"ecparam", "-name", "prime256v1", "-genkey", "-noout", "-out", ca_key}, "make the CA key");
    Openssl({"req", "-x509", "-new", "-key", ca_key, "-sha256", "-days", days, "-subj",
             "/O=LineRides-CPU/CN=LineRides-CPU CA", "-out", ca_crt},
            "make the CA certificate");
    const std::string grants = MakeIdentities(init, names, tmp, ca_key, ca_crt);
    WriteText(tmp / "governance.xml", kGovernanceXml);
    WriteText(tmp / "permissions.xml",
              "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!-- LineRides-CPU service: the service "
              "publishes states, results and statuses and reads commands; clients command and "
              "read; observers read. -->\n<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
              "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170801/"
              "omg_shared_ca_permissions.xsd\">\n  <permissions>\n" +
                  grants + "  </permissions>\n</dds>\n");
    for (const char* doc : {"governance", "permissions"})
      Openssl({"smime", "-sign", "-in", (tmp / (std::string(doc) + ".xml")).string(), "-text", "-out",
               (tmp / (std::string(doc) + ".p7s")).string(), "-signer", ca_crt, "-inkey", ca_key},
              std::string("sign the ") + doc);
    ::umask(old_umask);
    MoveIntoPlace(tmp, dir);
    fs::remove_all(tmp);
  } catch (...) {
    ::umask(old_umask);
    fs::remove_all(tmp);
    throw;
  }
  say(fmt::format("umv security init: {} ready: CA, identities {} (keys mode 0600), signed "
                  "governance and permissions",
                  dir.string(), fmt::join(names, ", ")));
}

std::vector<std::pair<std::string, std::string>> SecurityProperties(const SecurityOptions& o) {
  if (o.name.empty())
    throw common::ConfigError("--security " + o.dir + " needs --as NAME: the identity to use (a name "
                              "given to umv security init)");
  const fs::path dir = fs::absolute(o.dir);
  const fs::path ca = dir / kCaCert, cert = dir / (o.name + ".crt"), key = dir / (o.name + ".key"),
                 gov = dir / kGovernance, perms = dir / kPermissions;
  auto uri = [](const fs::path& f) { return "file://" + f.string(); };
  const std::vector<std::pair<std::string, std::string>> properties{
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", uri(ca)},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(cert)},
      {"dds.sec.auth.builtin.PKI-DH.private_key", uri(key)},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(ca)},
      {"dds.sec.access.builtin.Access-Permissions.governance", uri(gov)},
      {"dds.sec.access.builtin.Access-Permissions.permissions", uri(perms)},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"}};
  if (!o.check) return properties;
  for (const fs::path& f : {ca, cert, key, gov, perms})
    if (!fs::exists(f))
      throw common::ConfigError(f.string() + ": missing (make the folder with umv security init " +
                                o.dir + " --clients NAME...; the identity is --as " + o.name + ")");
  auto fail = [](const fs::path& f, const std::string& what) { throw common::ConfigError(f.string() + ": " + what); };
  ToolRun r = Run({"openssl", "verify", "-CAfile", ca.string(), cert.string()});
  if (r.code != 0) {
    if (r.out.find("expired") != std::string::npos) fail(cert, "the certificate has expired (make a new one)");
    if (r.out.find("not yet valid") != std::string::npos) fail(cert, "the certificate is not valid yet");
    fail(cert, "not issued by the folder's CA " + ca.string() + " (" + r.out.substr(0, r.out.find('\n')) + ")");
  }
  // the key must be the certificate's
  const ToolRun pub_cert = Run({"openssl", "x509", "-in", cert.string(), "-noout", "-pubkey"});
  const ToolRun pub_key = Run({"openssl", "pkey", "-in", key.string(), "-pubout"});
  if (pub_key.code != 0) fail(key, "not a readable private key");
  if (pub_cert.out != pub_key.out) fail(key, "does not belong to " + cert.string());
  // both documents signed by the CA; the verified permissions text (openssl prints it) must
  // grant the certificate's subject
  std::string permissions_text;
  for (const fs::path& doc : {gov, perms}) {
    r = Run({"openssl", "smime", "-verify", "-in", doc.string(), "-CAfile", ca.string()});
    if (r.code != 0) fail(doc, "its signature does not verify against " + ca.string() + ": tampered, or signed by another CA");
    if (doc == perms) permissions_text = r.out;
  }
  const std::string subject = Rfc2253Subject(cert.string());
  if (permissions_text.find("<subject_name>" + subject + "</subject_name>") == std::string::npos)
    fail(perms, "no grant for " + subject + " (the subject of " + cert.string() +
                    "): make the folder again with this name");
  return properties;
}

}  // namespace service
