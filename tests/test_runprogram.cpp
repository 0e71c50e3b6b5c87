// feather-runprogram, the RunProgram helper: run through pipes as a renderer
// runs it, with several requests (good, bad, good), each reply checked byte
// for byte against what feather_detail.so emits for the same payload and
// detail once the '\377' framing is removed; its messages, its limits, its
// command line; and the request-line parser and the serving loop in process.
#include "dso_support.h"
#include "fixtures.h"

#include "feathers/core/payload.h"
#include "feathers/runprogram/runprogram.h"

#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstdio>
#include <random>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace {

using namespace feathers;
using dsotest::dso;

const std::string kProgram = std::string(FEATHERS_BINARY_DIR) + "/bin/feather-runprogram";

/// What one run of the program gave.
struct Outcome {
  int status = -1;  ///< exit status, or -1 when it did not exit normally
  std::string out, err;
};

/// Runs the program with args and extra environment entries ("NAME=value"),
/// writing input to its standard input from another thread (so that neither
/// side blocks on a full pipe) and reading its standard output and error.
Outcome run(const std::vector<std::string>& args, const std::string& input,
        const std::vector<std::string>& env = {}) {
  Outcome r;
  int in[2], out[2];
  if (::pipe(in) != 0 || ::pipe(out) != 0) return r;
  std::FILE* err = std::tmpfile();
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, in[0], 0);
  posix_spawn_file_actions_adddup2(&fa, out[1], 1);
  posix_spawn_file_actions_adddup2(&fa, ::fileno(err), 2);
  for (int fd : {in[0], in[1], out[0], out[1]}) posix_spawn_file_actions_addclose(&fa, fd);
  std::vector<std::string> argv_text = {kProgram};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env_text(env);
  for (char** e = environ; *e; ++e) env_text.emplace_back(*e);
  std::vector<char*> envp;
  for (std::string& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);
  pid_t pid = -1;
  const int spawned = posix_spawn(&pid, kProgram.c_str(), &fa, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  ::close(in[0]);
  ::close(out[1]);
  // A program that exits before reading its input (--help, a bad flag)
  // closes the pipe: the write then fails with EPIPE instead of the signal
  // killing this test.
  std::signal(SIGPIPE, SIG_IGN);
  std::thread writer([&] {
    std::size_t done = 0;
    while (spawned == 0 && done < input.size()) {
      const ssize_t n = ::write(in[1], input.data() + done, input.size() - done);
      if (n <= 0) break;
      done += std::size_t(n);
    }
    ::close(in[1]);
  });
  char buf[65536];
  for (ssize_t n; (n = ::read(out[0], buf, sizeof buf)) > 0;) r.out.append(buf, std::size_t(n));
  ::close(out[0]);
  writer.join();
  int status = 0;
  if (spawned == 0 && ::waitpid(pid, &status, 0) == pid && WIFEXITED(status))
    r.status = WEXITSTATUS(status);
  std::rewind(err);
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, err)) > 0;) r.err.append(buf, n);
  std::fclose(err);
  return r;
}

/// The replies of a run's output, each without its '\377'. The output must
/// end with one.
std::vector<std::string> replies(const std::string& out) {
  std::vector<std::string> r;
  std::size_t start = 0;
  for (std::size_t end; (end = out.find(kRunProgramEnd, start)) != std::string::npos;
       start = end + 1)
    r.push_back(out.substr(start, end - start));
  EXPECT_EQ(start, out.size()) << "output after the last reply";
  return r;
}

/// A detail as a renderer writes it: shortest decimal that reads back exact.
std::string detail_text(float d) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, d);
  return std::string(buf, r.ptr);
}

std::string payload_of(std::uint32_t seed, int feathers, int samples) {
  std::mt19937 rng(seed);
  return encode_payload(test::random_set(rng, feathers, samples));
}

class RunProgram : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(dso().is_open()) << dso().error(); }
};

TEST_F(RunProgram, RepliesMatchTheDsoByteForByte) {
  struct Request {
    std::string line;
    std::string payload;  ///< empty: a refused request
    float detail = 0.0f;
  };
  std::vector<Request> requests;
  auto good = [&](std::string payload, float detail) {
    requests.push_back({detail_text(detail) + " " + payload, payload, detail});
  };
  good(payload_of(1, 3, 1), RI_INFINITY);
  requests.push_back({"100 FD1 1 1 0 1 1 F nonsense", "", 0.0f});  // a bad payload
  good(payload_of(2, 2, 3), 50.0f);                               // motion blur
  requests.push_back({"not-a-number " + payload_of(3, 1, 1), "", 0.0f});
  good(payload_of(4, 5, 2), 3.5f);
  requests.push_back({"", "", 0.0f});  // an empty line
  good(payload_of(5, 1, 1), 1e6f);
  std::string input;
  for (const Request& q : requests) input += q.line + "\n";
  const Outcome r = run({}, input);
  EXPECT_EQ(r.status, 0) << r.err;
  const std::vector<std::string> got = replies(r.out);
  ASSERT_EQ(got.size(), requests.size());
  for (std::size_t i = 0; i < requests.size(); ++i) {
    SCOPED_TRACE("request " + std::to_string(i + 1));
    if (requests[i].payload.empty()) {
      EXPECT_EQ(got[i], "");
      continue;
    }
    const dsotest::Emission e = dsotest::render(requests[i].payload, requests[i].detail);
    ASSERT_FALSE(e.rib.empty());
    EXPECT_TRUE(got[i] == e.rib) << "the reply differs from the DSO's RIB";
  }
  // One message per refused request, naming it.
  const auto lines = dsotest::lines_of(r.err);
  ASSERT_EQ(lines.size(), 3u) << r.err;
  EXPECT_EQ(lines[0].rfind("feather-runprogram: error: request 2: bad payload", 0), 0u) << lines[0];
  EXPECT_EQ(lines[1].rfind("feather-runprogram: error: request 4: the detail", 0), 0u) << lines[1];
  EXPECT_EQ(lines[2].rfind("feather-runprogram: error: request 6: ", 0), 0u) << lines[2];
}

TEST_F(RunProgram, NoInputNoReply) {
  const Outcome r = run({}, "");
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "");
}

TEST_F(RunProgram, TooLongRequestIsRefusedAndTheNextServed) {
  const std::string small = payload_of(6, 1, 1), large = payload_of(7, 40, 2);
  ASSERT_LT(small.size() + 10, large.size());
  const std::string limit = std::to_string(small.size() + 10);
  const Outcome r = run({}, "1e38 " + large + "\n1e38 " + small + "\n",
                    {"FEATHERS_MAX_REQUEST_BYTES=" + limit});
  EXPECT_EQ(r.status, 0) << r.err;
  const std::vector<std::string> got = replies(r.out);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0], "");
  EXPECT_TRUE(got[1] == dsotest::render(small, RI_INFINITY).rib);
  const auto lines = dsotest::lines_of(r.err);
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_NE(lines[0].find("request 1: longer than " + limit + " bytes"), std::string::npos)
      << lines[0];
  EXPECT_NE(lines[0].find("FEATHERS_MAX_REQUEST_BYTES"), std::string::npos) << lines[0];
}

TEST_F(RunProgram, HelpVersionAndBadArguments) {
  const Outcome help = run({"--help"}, "");
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("usage: feather-runprogram"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("\\377"), std::string::npos) << "the help names the framing";
  const Outcome version = run({"--version"}, "");
  EXPECT_EQ(version.status, 0);
  EXPECT_EQ(version.out, std::string("feather-runprogram ") + FEATHERS_VERSION_STRING + "\n");
  const Outcome bad = run({"--no-such-flag"}, "");
  EXPECT_EQ(bad.status, 2);
  EXPECT_EQ(bad.out, "");
  EXPECT_NE(bad.err.find("unknown argument '--no-such-flag'"), std::string::npos) << bad.err;
  const Outcome limit = run({}, "1 x\n", {"FEATHERS_MAX_REQUEST_BYTES=lots"});
  EXPECT_EQ(limit.status, 1);
  EXPECT_NE(limit.err.find("FEATHERS_MAX_REQUEST_BYTES=lots"), std::string::npos) << limit.err;
}

// ---------------------------------------------------------------------------
// In process

TEST(RunProgramRequest, Parses) {
  RunProgramRequest q;
  std::string why;
  ASSERT_TRUE(parse_runprogram_request("1e+38 FD1 1 2", q, why)) << why;
  EXPECT_EQ(q.detail, 1e38f);
  EXPECT_EQ(q.data, "FD1 1 2");
  ASSERT_TRUE(parse_runprogram_request("0.25  two spaces", q, why)) << why;
  EXPECT_EQ(q.detail, 0.25f);
  EXPECT_EQ(q.data, " two spaces") << "the data is the rest of the line, as it is";
  ASSERT_TRUE(parse_runprogram_request("inf x", q, why)) << why;
  EXPECT_TRUE(std::isinf(q.detail));
}

TEST(RunProgramRequest, Refuses) {
  for (const char* line : {"", "100", "100 ", " FD1", "1x FD1", "+1 FD1", "1,5 FD1", "x FD1"}) {
    RunProgramRequest q;
    std::string why;
    EXPECT_FALSE(parse_runprogram_request(line, q, why)) << "'" << line << "'";
    EXPECT_FALSE(why.empty()) << "'" << line << "'";
  }
}

/// serve_runprogram over in-memory streams.
struct Served {
  bool ok = false;
  RunProgramStats stats;
  std::string out;
  std::vector<std::string> messages;
};
Served serve(const std::string& input, std::size_t max_line) {
  Served s;
  std::string in_copy = input;
  std::FILE* in = in_copy.empty() ? std::tmpfile() : fmemopen(in_copy.data(), in_copy.size(), "r");
  char* out_data = nullptr;
  std::size_t out_size = 0;
  std::FILE* out = open_memstream(&out_data, &out_size);
  s.ok = serve_runprogram(in, out, max_line,
                          [&](const std::string& what) { s.messages.push_back(what); }, s.stats);
  std::fclose(out);
  std::fclose(in);
  s.out.assign(out_data, out_size);
  std::free(out_data);
  return s;
}

TEST(RunProgramServe, ALastLineWithoutItsNewlineIsServed) {
  ASSERT_TRUE(dso().is_open()) << dso().error();
  const std::string payload = payload_of(8, 2, 1);
  const Served s = serve("10 " + payload + "\n10 " + payload, 1 << 20);
  EXPECT_TRUE(s.ok);
  EXPECT_EQ(s.stats.requests, 2u);
  EXPECT_EQ(s.stats.refused, 0u);
  EXPECT_TRUE(s.messages.empty());
  const std::string rib = dsotest::render(payload, 10.0f).rib;
  EXPECT_TRUE(s.out == rib + kRunProgramEnd + rib + kRunProgramEnd);
}

TEST(RunProgramServe, LinesOverTheLimitAcrossReadsAreSkippedWhole) {
  // Longer than the reader's buffer, so the line spans several reads.
  const std::string junk(200000, 'x');
  const Served s = serve("1 " + junk + "\n\n1 " + junk, 1000);
  EXPECT_TRUE(s.ok);
  EXPECT_EQ(s.stats.requests, 3u);
  EXPECT_EQ(s.stats.refused, 3u);
  EXPECT_EQ(s.out, std::string(3, kRunProgramEnd));
  ASSERT_EQ(s.messages.size(), 3u);
  EXPECT_EQ(s.messages[0].rfind("error: request 1: longer than 1000 bytes", 0), 0u) << s.messages[0];
  EXPECT_EQ(s.messages[1].rfind("error: request 2: expected \"detail data\"", 0), 0u) << s.messages[1];
  EXPECT_EQ(s.messages[2].rfind("error: request 3: longer than", 0), 0u) << s.messages[2];
}

}  // namespace
