#pragma once
// DDS Security (PKI-DH authentication, Access-Permissions, AES-GCM-GMAC
// encryption) for a participant, from a folder that deploy/make-certs.sh
// writes:
//   DIR/ca.pem                      identity and permissions CA
//   DIR/governance.p7s              the domain's rules, signed by the CA
//   DIR/<identity>.cert.pem         the participant's certificate
//   DIR/<identity>.key.pem          its private key
//   DIR/<identity>.permissions.p7s  its grants, signed by the CA
//
// Fast DDS 2.9 refuses a broken identity with "Cannot create participant due
// to initialization error" and no reason, and silently runs without security
// when a property is missing. So check_security() verifies every file the
// way the plugins will (parse, signatures against the CA, key against the
// certificate, subject and validity of the grant) and names the file and the
// reason, and Participant::create refuses to start a secured participant
// unless every property is set: it fails closed.
#include <string>
#include <utility>
#include <vector>

#include "engram/runtime/dds_env.hpp"
#include "engram/runtime/result.hpp"

namespace engram::rt {

struct SecurityConfig {
  std::string dir;       // empty: security off
  std::string identity;  // the file stem in dir: camera, planner, console, ...
  bool enabled() const noexcept { return !dir.empty(); }
};

struct SecurityFiles {
  std::string ca, cert, key, governance, permissions;
};

/// Not real-time safe. The file paths for an identity (absolute).
SecurityFiles security_files(const SecurityConfig& cfg);

/// Not real-time safe. Verifies every file: exit code 1 and a message naming
/// the file and the reason when one is missing, unreadable, unparsable,
/// signed by another CA, tampered with, not yet or no longer valid, or
/// granted to another subject.
Status check_security(const SecurityConfig& cfg);

/// Not real-time safe. The nine participant properties (name, value) that
/// turn the built-in plugins on for these files.
std::vector<std::pair<std::string, std::string>> security_properties(const SecurityFiles& f);

/// Not real-time safe. From ENGRAM_SECURITY_DIR and ENGRAM_IDENTITY as
/// read_dds_env read them (the identity defaulting to `default_identity`),
/// for tools without a config.
SecurityConfig security_from_env(const DdsEnv& env, const std::string& default_identity);

}  // namespace engram::rt
