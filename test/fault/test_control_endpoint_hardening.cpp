// Control-endpoint hardening (issue 7), what test/module/test_control_endpoint.cpp does not cover yet: a client
// that floods without reading its replies, one that sends an endless line, and connection churn beyond
// max_clients cannot make the endpoint's memory grow (bounded buffers), and the module keeps being served.
// (Covered there: a flooding and a stalled client do not delay the cycle, max_clients, over-long lines.)
#include "check.hpp"
#include "wait.hpp"

#include "naowalk/module/control_endpoint.hpp"
#include "naowalk/module/locomotion_module.hpp"

#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <string>
#include <thread>

using namespace naowalk;
using namespace naowalk::module;

namespace {

long residentKb() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
  return 0;
}

std::string path(const char* tag) {
  return "/tmp/naowalk-fault-ctl-" + std::to_string(::getpid()) + "-" + tag + ".sock";
}

/// Write `bytes` for `seconds` without blocking and without reading; returns the bytes the endpoint took.
long flood(int fd, const std::string& bytes, double seconds) {
  long sent = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    const ssize_t w = ::send(fd, bytes.data(), bytes.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
    if (w > 0) sent += w;
    else if (w < 0 && errno != EAGAIN && errno != EWOULDBLOCK) break;  // disconnected by the endpoint
    else std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return sent;
}

}  // namespace

TEST_CASE(floods_endless_lines_and_churn_do_not_grow_memory) {
  LocomotionModule m(LocomotionModule::Parameters{}, WalkingEngine::Parameters{});
  m.setMessageSink([](const std::string&) {});
  ControlEndpoint::Parameters p;
  p.max_line_length = 256;
  p.max_clients = 4;
  auto ep = ControlEndpoint::listenUnix(m, path("h"), p);
  ep->start();
  std::string status_lines;
  for (int i = 0; i < 200; ++i) status_lines += "status\n";
  {  // warm-up: the endpoint's buffers and the reply strings exist once
    ControlClient w;
    CHECK(w.connectUnix(path("h")));
    flood(w.nativeHandle(), status_lines, 0.2);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // settle (the RSS baseline only)
  const long rss0 = residentKb();

  // 1. Flooding without ever reading: replies back up in the socket, the endpoint stops reading that client.
  ControlClient flooder;
  CHECK(flooder.connectUnix(path("h")));
  const long flooded = flood(flooder.nativeHandle(), status_lines, 1.5);
  // 2. An endless line (no newline): rejected once it passes max_line_length, then the client is dropped.
  ControlClient endless;
  CHECK(endless.connectUnix(path("h")));
  const long endless_sent = flood(endless.nativeHandle(), std::string(4096, 'x'), 1.0);
  std::string reply;
  CHECK(endless.readLine(reply, 2.0));
  CHECK_EQ(reply, std::string("error: line too long"));
  // 3. Churn: 300 connections opened and closed, with the limit full (flooder + 3 more).
  ControlClient a, b, d;
  CHECK(a.connectUnix(path("h")));
  CHECK(b.connectUnix(path("h")));
  CHECK(d.connectUnix(path("h")));
  for (ControlClient* c : {&a, &b, &d}) {  // all three are being served (not refused): the limit (4) is full
    CHECK(c->request("help", reply, 2.0));
    CHECK_EQ(reply.rfind("commands:", 0), 0u);
  }
  int refused = 0;
  for (int i = 0; i < 300; ++i) {
    ControlClient c;
    if (!c.connectUnix(path("h"))) continue;
    if (i % 2 == 0) {
      std::string r;
      if (c.readLine(r, 2.0) && r == "error: too many clients") ++refused;
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const long rss1 = residentKb();
  std::printf("flooded %ld bytes, endless line: %ld bytes accepted before the drop, %d refused over the limit, "
              "VmRSS %ld -> %ld kB\n", flooded, endless_sent, refused, rss0, rss1);
  CHECK_GT(flooded, 10000);     // the flood really happened
  CHECK_LT(endless_sent, 4 << 20);  // the endless line was cut off (it would have taken ~all 4 MB/s otherwise)
  CHECK_GT(refused, 100);       // the limit held through the churn
  CHECK_LE(ep->clientCount(), 4u);
#if defined(__SANITIZE_ADDRESS__)
  (void)rss1;  // ASan quarantines freed memory, so resident size says nothing about bounded buffers there
#else
  CHECK_LT(rss1 - rss0, 1024);  // bounded buffers: < 1 MB growth
#endif
  // A well-behaved client is still served.
  ControlClient good;
  a.close();
  CHECK(test::waitUntil([&] { return ep->clientCount() < 4; }));  // the endpoint has seen a go
  CHECK(good.connectUnix(path("h")));
  CHECK(good.request("moveIsActive", reply, 2.0));
  CHECK_EQ(reply, std::string("false"));
  ep->stop();
}

NAOWALK_TEST_MAIN()
