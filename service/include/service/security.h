// DDS-Security for the service: who may command the robot. `umv security init` makes a
// certificate authority (ECDSA P-256, with the openssl command), an identity for the
// service and one per client or observer, and the governance and permissions documents
// signed by the CA: authentication (PKI-DH), access control and AES-GCM encryption of
// discovery, liveliness and data on every topic. Clients may publish driving and stunt
// commands and read states, results and statuses; observers may only read; only the
// service may publish states, results and statuses.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace service {

/// The files `umv security init` writes into its folder.
inline constexpr const char* kCaCert = "ca.crt";
inline constexpr const char* kCaKey = "ca.key";
inline constexpr const char* kGovernance = "governance.p7s";
inline constexpr const char* kPermissions = "permissions.p7s";
/// The service's identity name (certificate "service.crt", key "service.key").
inline constexpr const char* kServiceIdentity = "service";

struct SecurityInit {
  std::string dir;
  std::vector<std::string> clients;    ///< may command and read
  std::vector<std::string> observers;  ///< may only read
  int days = 365;                      ///< validity of every certificate [days]
  bool force = false;                  ///< replace existing keys
};

/// Makes the folder's CA, identities and signed documents (temporary files first, then
/// renamed into place; private keys mode 0600). Throws common::ConfigError for a bad name,
/// existing keys without `force`, or an openssl failure (with its message).
void InitSecurity(const SecurityInit& init, const std::function<void(const std::string&)>& say);

/// A participant's security: the folder of `umv security init` and the identity to use.
struct SecurityOptions {
  std::string dir;   ///< empty: security off
  std::string name;  ///< identity (certificate NAME.crt, key NAME.key)
  bool check = true; ///< test aid: false skips SecurityProperties' checks (Fast DDS must refuse)
  bool enabled() const { return !dir.empty(); }
};

/// Checks the identity's files before Fast DDS sees them and returns the participant
/// properties (file:/// URIs) of the builtin PKI-DH, Access-Permissions and AES-GCM-GMAC
/// plugins. Throws common::ConfigError naming the file and the problem: missing, a
/// certificate not issued by the folder's CA, expired or not yet valid, a key that does not
/// belong to it, a document whose CA signature does not verify (tampered), or a subject
/// with no grant in the permissions.
std::vector<std::pair<std::string, std::string>> SecurityProperties(const SecurityOptions& options);

}  // namespace service
