#include "engram/runtime/security.hpp"
#include "engram/runtime/dds_env.hpp"

#include <fmt/core.h>
#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>

#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <iomanip>
#include <sstream>

namespace engram::rt {
namespace {

template <typename T, void (*F)(T*)>
struct Free {
  void operator()(T* p) const noexcept { F(p); }
};
using X509Ptr = std::unique_ptr<X509, Free<X509, X509_free>>;
using KeyPtr = std::unique_ptr<EVP_PKEY, Free<EVP_PKEY, EVP_PKEY_free>>;
using BioPtr = std::unique_ptr<BIO, Free<BIO, BIO_free_all>>;
using Pkcs7Ptr = std::unique_ptr<PKCS7, Free<PKCS7, PKCS7_free>>;
using StorePtr = std::unique_ptr<X509_STORE, Free<X509_STORE, X509_STORE_free>>;

std::string ssl_reason() {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (e == 0) return "no detail from OpenSSL";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return buf;
}

Result<std::string> read_file(const std::string& path, const char* what) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return make_error(fmt::format("security: {} {} does not exist", what, path));
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(fmt::format("security: {} {} cannot be read (permissions?)", what, path));
  std::ostringstream s;
  s << in.rdbuf();
  if (s.str().empty()) return make_error(fmt::format("security: {} {} is empty", what, path));
  return s.str();
}

BioPtr mem_bio(const std::string& s) { return BioPtr(BIO_new_mem_buf(s.data(), static_cast<int>(s.size()))); }

Result<X509Ptr> read_cert(const std::string& path, const char* what) {
  auto text = read_file(path, what);
  if (!text) return text.error();
  auto bio = mem_bio(text.value());
  X509Ptr c(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
  if (!c) return make_error(fmt::format("security: {} {} is not a PEM certificate ({})", what, path, ssl_reason()));
  const ASN1_TIME* nb = X509_get0_notBefore(c.get());
  const ASN1_TIME* na = X509_get0_notAfter(c.get());
  if (X509_cmp_current_time(nb) > 0) return make_error(fmt::format("security: {} {} is not valid yet", what, path));
  if (X509_cmp_current_time(na) < 0) return make_error(fmt::format("security: {} {} has expired", what, path));
  return c;
}

std::string subject_rfc2253(X509* c) {
  BioPtr out(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(out.get(), X509_get_subject_name(c), 0, XN_FLAG_RFC2253);
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

std::string between(const std::string& s, const std::string& open, const std::string& close) {
  const auto a = s.find(open);
  if (a == std::string::npos) return {};
  const auto b = s.find(close, a + open.size());
  if (b == std::string::npos) return {};
  std::string v = s.substr(a + open.size(), b - a - open.size());
  const auto first = v.find_first_not_of(" \t\r\n");
  const auto last = v.find_last_not_of(" \t\r\n");
  return first == std::string::npos ? std::string{} : v.substr(first, last - first + 1);
}

// "2026-12-12T10:00:00" as local time, the way Fast DDS 2.9 reads it.
bool parse_local(const std::string& s, std::time_t& out) {
  std::tm tm{};
  std::istringstream in(s);
  in >> std::get_time(&tm, "%Y-%m-%dT%H:%M:%S");
  if (in.fail()) return false;
  tm.tm_isdst = -1;
  out = std::mktime(&tm);
  return out != static_cast<std::time_t>(-1);
}

// An S/MIME document signed by the CA: its content, or why not.
Result<std::string> verified_document(const std::string& path, const char* what, X509* ca) {
  auto text = read_file(path, what);
  if (!text) return text.error();
  auto bio = mem_bio(text.value());
  BIO* content = nullptr;
  Pkcs7Ptr p7(SMIME_read_PKCS7(bio.get(), &content));
  BioPtr content_owner(content);
  if (!p7) return make_error(fmt::format("security: {} {} is not an S/MIME signed document ({})", what, path, ssl_reason()));
  StorePtr store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  BioPtr out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) != 1) {
    return make_error(fmt::format("security: {} {} fails its signature check against the CA (signed by another CA, or "
                                  "changed after signing): {}",
                                  what, path, ssl_reason()));
  }
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

}  // namespace

SecurityFiles security_files(const SecurityConfig& cfg) {
  std::error_code ec;
  std::string dir = std::filesystem::absolute(cfg.dir, ec).lexically_normal().string();
  if (ec) dir = cfg.dir;
  if (!dir.empty() && dir.back() == '/') dir.pop_back();
  SecurityFiles f;
  f.ca = dir + "/ca.pem";
  f.governance = dir + "/governance.p7s";
  f.cert = dir + "/" + cfg.identity + ".cert.pem";
  f.key = dir + "/" + cfg.identity + ".key.pem";
  f.permissions = dir + "/" + cfg.identity + ".permissions.p7s";
  return f;
}

Status check_security(const SecurityConfig& cfg) {
  if (!cfg.enabled()) return {};
  std::error_code ec;
  if (!std::filesystem::is_directory(cfg.dir, ec)) {
    return make_error(fmt::format("security: {} is not a folder (dds.security_dir; make one with deploy/make-certs.sh)", cfg.dir));
  }
  if (cfg.identity.empty() || cfg.identity.find('/') != std::string::npos) {
    return make_error(fmt::format("security: identity '{}' is not a file name", cfg.identity));
  }
  const SecurityFiles f = security_files(cfg);
  auto ca = read_cert(f.ca, "CA certificate");
  if (!ca) return ca.error();
  const std::uint32_t ku = X509_get_key_usage(ca.value().get());
  if (ku != UINT32_MAX && !(ku & KU_DIGITAL_SIGNATURE)) {
    return make_error(fmt::format("security: CA certificate {} lacks keyUsage digitalSignature, so the governance and "
                                  "permissions it signs cannot be verified",
                                  f.ca));
  }
  auto cert = read_cert(f.cert, "identity certificate");
  if (!cert) return cert.error();
  if (X509_verify(cert.value().get(), X509_get0_pubkey(ca.value().get())) != 1) {
    ERR_clear_error();
    return make_error(fmt::format("security: identity certificate {} is not signed by the CA in {}", f.cert, f.ca));
  }
  {
    auto text = read_file(f.key, "private key");
    if (!text) return text.error();
    auto bio = mem_bio(text.value());
    KeyPtr key(PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr));
    if (!key) return make_error(fmt::format("security: private key {} is not a PEM key ({})", f.key, ssl_reason()));
    if (X509_check_private_key(cert.value().get(), key.get()) != 1) {
      ERR_clear_error();
      return make_error(fmt::format("security: private key {} does not belong to certificate {}", f.key, f.cert));
    }
  }
  auto gov = verified_document(f.governance, "governance", ca.value().get());
  if (!gov) return gov.error();
  if (gov.value().find("<domain_access_rules") == std::string::npos) {
    return make_error(fmt::format("security: governance {} holds no <domain_access_rules>", f.governance));
  }
  auto perm = verified_document(f.permissions, "permissions", ca.value().get());
  if (!perm) return perm.error();
  const std::string subject = between(perm.value(), "<subject_name>", "</subject_name>");
  const std::string want = subject_rfc2253(cert.value().get());
  if (subject != want) {
    return make_error(fmt::format("security: permissions {} grant subject '{}', the certificate {} is '{}'", f.permissions,
                                  subject, f.cert, want));
  }
  std::time_t nb = 0, na = 0;
  const std::string nbs = between(perm.value(), "<not_before>", "</not_before>");
  const std::string nas = between(perm.value(), "<not_after>", "</not_after>");
  if (!parse_local(nbs, nb) || !parse_local(nas, na)) {
    return make_error(fmt::format("security: permissions {}: validity '{}' .. '{}' is not YYYY-MM-DDTHH:MM:SS", f.permissions, nbs, nas));
  }
  const std::time_t now = std::time(nullptr);
  if (now < nb) return make_error(fmt::format("security: permissions {} are not valid before {} (local time)", f.permissions, nbs));
  if (now > na) return make_error(fmt::format("security: permissions {} expired at {} (local time)", f.permissions, nas));
  return {};
}

std::vector<std::pair<std::string, std::string>> security_properties(const SecurityFiles& f) {
  const std::string pki = "dds.sec.auth.builtin.PKI-DH.", acc = "dds.sec.access.builtin.Access-Permissions.";
  return {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {pki + "identity_ca", "file://" + f.ca},
      {pki + "identity_certificate", "file://" + f.cert},
      {pki + "private_key", "file://" + f.key},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {acc + "permissions_ca", "file://" + f.ca},
      {acc + "governance", "file://" + f.governance},
      {acc + "permissions", "file://" + f.permissions},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
}

SecurityConfig security_from_env(const DdsEnv& env, const std::string& default_identity) {
  return SecurityConfig{env.security_dir, env.identity.empty() ? default_identity : env.identity};
}

}  // namespace engram::rt
