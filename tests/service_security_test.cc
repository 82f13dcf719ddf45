// DDS-Security of the service over real Fast DDS (loopback UDP, a domain per test): `umv
// security init` files and modes; set-up errors named before Fast DDS sees them; an
// authorized client drives and hops while participants without security, with another CA's
// identity or with an expired certificate never see a state and cannot trigger a stunt; an
// observer reads states but cannot command; tampered permissions stop the service at start.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "common/fields.h"
#include "service/client.h"
#include "service/process.h"
#include "service/security.h"
#include "umv_cli.h"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int Domain(int k) { return 200 + static_cast<int>(getpid() % 6) * 5 + k; }

class SecurityTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("umv_sec_" + std::to_string(getpid()) + "_" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override {
    if (serve_) {
      serve_->Signal(SIGTERM);
      serve_->Wait(10s);
    }
    if (!HasFailure()) fs::remove_all(root_);
  }
  // umv security init DIR ...; must succeed
  fs::path Init(const std::string& name, const std::string& args) {
    const fs::path dir = root_ / name;
    const auto r = umv_test::RunUmv("security init " + dir.string() + " " + args);
    EXPECT_EQ(r.code, 0) << r.out << r.err;
    return dir;
  }
  void Serve(const fs::path& dir, int domain) {
    log_ = root_ / "serve.log";
    serve_ = std::make_unique<service::ChildProcess>(
        std::vector<std::string>{std::getenv("UMV_BINARY"), "serve", "--policy", "policies/minihop/policy.bin",
                                 "--domain", std::to_string(domain), "--time-scale", "4", "--security",
                                 dir.string()},
        log_.string());
  }
  fs::path root_, log_;
  std::unique_ptr<service::ChildProcess> serve_;
};

// makes an expired certificate for `name` signed by the folder's CA (openssl ca with dates
// in the past), replacing NAME.crt
void MakeExpired(const fs::path& dir, const std::string& name) {
  const fs::path cnf = dir / "expired.cnf";
  std::ofstream(cnf) << "[ca]\ndefault_ca = d\n[d]\ndatabase = " << (dir / "index.txt").string()
                     << "\nnew_certs_dir = " << dir.string() << "\nserial = " << (dir / "serial").string()
                     << "\ndefault_md = sha256\npolicy = p\n[p]\ncommonName = supplied\norganizationName = optional\n";
  std::ofstream(dir / "index.txt");
  std::ofstream(dir / "serial") << "1000\n";
  const std::string d = dir.string() + "/";
  const std::string cmd = "openssl req -new -key " + d + name + ".key -subj /O=LineRides-CPU/CN=" + name +
                          " -out " + d + name + ".csr 2>/dev/null && openssl ca -batch -notext -preserveDN -config " +
                          cnf.string() + " -cert " + d + "ca.crt -keyfile " + d + "ca.key -in " + d + name +
                          ".csr -out " + d + name + ".crt -startdate 20200101000000Z -enddate 20200201000000Z 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

TEST_F(SecurityTest, InitWritesPrivateKeysAndNeverReplacesThem) {
  const fs::path dir = Init("pki", "--clients alice bob --observers olga");
  for (const char* f : {"ca.crt", "ca.key", "service.crt", "service.key", "alice.key", "bob.crt", "olga.crt",
                        "governance.p7s", "permissions.p7s"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  for (const char* key : {"ca.key", "service.key", "alice.key", "bob.key", "olga.key"}) {
    struct stat st {};
    ASSERT_EQ(::stat((dir / key).c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0600u) << key;
  }
  const std::string key = Slurp(dir / "alice.key");
  auto r = umv_test::RunUmv("security init " + dir.string() + " --clients alice");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("ca.key exists"), std::string::npos) << r.err;
  EXPECT_EQ(Slurp(dir / "alice.key"), key);  // untouched
  r = umv_test::RunUmv("security init " + dir.string() + " --clients alice --force");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(Slurp(dir / "alice.key"), key);
  r = umv_test::RunUmv("security init " + (root_ / "x").string() + " --clients 'a b'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("identity name 'a b'"), std::string::npos) << r.err;
}

// the set-up problems are named before Fast DDS's "cannot create participant"
TEST_F(SecurityTest, BadSetUpsAreNamedWithTheFile) {
  const fs::path dir = Init("pki", "--clients alice");
  const fs::path other = Init("other", "--clients alice");
  auto message = [&](const fs::path& d, const std::string& name) {
    try {
      service::SecurityProperties({d.string(), name});
    } catch (const common::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(service::SecurityProperties({dir.string(), "alice"}).size(), 9u);
  EXPECT_NE(message(dir, "carol").find("carol.crt: missing"), std::string::npos) << message(dir, "carol");
  EXPECT_NE(message(dir, "").find("needs --as NAME"), std::string::npos);
  // another CA's certificate
  fs::copy_file(other / "alice.crt", dir / "mallory.crt");
  fs::copy_file(other / "alice.key", dir / "mallory.key");
  EXPECT_NE(message(dir, "mallory").find("not issued by the folder's CA"), std::string::npos)
      << message(dir, "mallory");
  // a key that is not the certificate's
  fs::copy_file(dir / "alice.crt", dir / "eve.crt");
  fs::copy_file(other / "alice.key", dir / "eve.key");
  EXPECT_NE(message(dir, "eve").find("does not belong to"), std::string::npos) << message(dir, "eve");
  // an expired certificate from the right CA
  fs::copy_file(dir / "alice.key", dir / "old.key");
  MakeExpired(dir, "old");
  EXPECT_NE(message(dir, "old").find("old.crt: the certificate has expired"), std::string::npos)
      << message(dir, "old");
  // a certificate of the right CA whose subject has no grant
  const std::string d = dir.string() + "/";
  const std::string zed = "openssl ecparam -name prime256v1 -genkey -noout -out " + d + "zed.key && openssl req -new -key " +
                          d + "zed.key -subj /O=LineRides-CPU/CN=zed -out " + d + "zed.csr && openssl x509 -req -in " + d +
                          "zed.csr -CA " + d + "ca.crt -CAkey " + d + "ca.key -CAcreateserial -days 5 -out " + d +
                          "zed.crt 2>/dev/null";
  ASSERT_EQ(std::system(zed.c_str()), 0);
  EXPECT_NE(message(dir, "zed").find("no grant for CN=zed,O=LineRides-CPU"), std::string::npos) << message(dir, "zed");
  // tampered permissions: the signed text changed
  std::string p = Slurp(dir / "permissions.p7s");
  p.replace(p.find("<default>DENY</default>"), 23, "<default>ALLOW</default>");
  std::ofstream(dir / "permissions.p7s", std::ios::binary) << p;
  EXPECT_NE(message(dir, "alice").find("permissions.p7s: its signature does not verify"), std::string::npos)
      << message(dir, "alice");
  // and the service refuses to start with it
  const auto r = umv_test::RunUmv("serve --policy policies/minihop/policy.bin --domain " +
                                  std::to_string(Domain(0)) + " --security " + dir.string());
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("permissions.p7s: its signature does not verify"), std::string::npos) << r.err;
}

TEST_F(SecurityTest, ServingBeyondLoopbackWithoutSecurityWarns) {
  const fs::path log = root_ / "network.log";
  service::ChildProcess serve({std::getenv("UMV_BINARY"), "serve", "--policy", "policies/minihop/policy.bin",
                               "--domain", std::to_string(Domain(2)), "--network"},
                              log.string());
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (Slurp(log).find("ready") == std::string::npos && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(100ms);
  serve.Signal(SIGTERM);
  serve.Wait(10s);
  EXPECT_NE(Slurp(log).find("WARNING: serving beyond loopback without DDS-Security"), std::string::npos) << Slurp(log);
}

service::ClientConfig Config(int domain, const fs::path& dir, const std::string& name, bool check = true) {
  service::ClientConfig c;
  c.transport.domain = domain;
  c.client_id = name.empty() ? "anonymous" : name;
  if (!dir.empty()) c.transport.security = {dir.string(), name, check};
  return c;
}

TEST_F(SecurityTest, OnlyAuthorizedClientsSeeStatesAndTriggerStunts) {
  const fs::path dir = Init("pki", "--clients alice mallory --observers olga");
  const fs::path other = Init("other", "--clients alice");
  const int domain = Domain(1);
  Serve(dir, domain);
  service::ServiceClient alice(Config(domain, dir, "alice"));
  ASSERT_TRUE(alice.WaitForService(40s)) << Slurp(log_);
  EXPECT_TRUE(alice.may_command());
  alice.SendDrive(1.0, 0.0, 0.5, 0.5);

  // intruders: no security at all, another CA's identity, an expired certificate (past the
  // set-up checks, so that Fast DDS and the service must refuse it)
  MakeExpired(dir, "mallory");
  std::vector<std::unique_ptr<service::ServiceClient>> intruders;
  intruders.push_back(std::make_unique<service::ServiceClient>(Config(domain, {}, "")));
  intruders.push_back(std::make_unique<service::ServiceClient>(Config(domain, other, "alice")));
  try {
    intruders.push_back(std::make_unique<service::ServiceClient>(Config(domain, dir, "mallory", false)));
  } catch (const std::runtime_error&) {
    // Fast DDS refused to create a participant with the expired identity: it sees nothing
  }
  for (auto& c : intruders) c->SendStunt("minihop");  // into the void, or refused
  // the observer reads but may not command
  service::ServiceClient olga(Config(domain, dir, "olga"));
  ASSERT_TRUE(olga.WaitForService(40s));
  EXPECT_FALSE(olga.may_command());
  EXPECT_THROW(olga.SendStunt("minihop"), std::runtime_error);

  // meanwhile the authorized client hops
  std::this_thread::sleep_for(1s);
  const std::string id = alice.SendStunt("minihop");
  const auto result = alice.WaitResult(id, 30s);
  ASSERT_TRUE(result) << Slurp(log_);
  EXPECT_TRUE(olga.last_state().has_value());
  for (auto& c : intruders) {
    EXPECT_FALSE(c->WaitForService(2s));
    EXPECT_FALSE(c->last_state().has_value()) << c->client_id();
    EXPECT_TRUE(c->results().empty());
  }
  // one stunt triggered, alice's
  const std::string log = Slurp(log_);
  std::size_t triggered = 0;
  for (std::size_t at = log.find("triggered"); at != std::string::npos; at = log.find("triggered", at + 1)) ++triggered;
  EXPECT_EQ(triggered, 1u) << log;
  EXPECT_NE(log.find("(request " + id + ") triggered"), std::string::npos) << log;
}

}  // namespace
