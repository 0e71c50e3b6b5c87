// feather-runprogram: the RunProgram procedural helper (runprogram.h). A
// renderer starts it for Procedural "RunProgram" ["feather-runprogram"
// "<payload>"] [bound] and talks to it through its standard input and
// output; messages go to standard error.
#include "feathers/core/input_limits.h"
#include "feathers/core/version.h"
#include "feathers/runprogram/runprogram.h"

#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

namespace {

/// The program's one message function: a line on standard error, prefixed
/// so that it is found in a renderer's log.
void report(const std::string& what) noexcept {
  std::fprintf(stderr, "feather-runprogram: %s\n", what.c_str());
  std::fflush(stderr);
}

constexpr const char* kUsage =
    "usage: feather-runprogram [--help] [--version]\n"
    "\n"
    "The RunProgram procedural helper of feathers (RISpec 3.2, RiProcRunProgram). A\n"
    "renderer runs it for\n"
    "  Procedural \"RunProgram\" [\"feather-runprogram\" \"<payload>\"] [bound]\n"
    "(ribgen --runprogram writes those) and writes one request per line on its standard\n"
    "input: the detail as a decimal number, a space, and the payload. For each, the\n"
    "program writes on its standard output the RIB of the feathers (what feather_detail\n"
    "emits for the payload), then the byte \\377, and flushes. It exits at the end of its\n"
    "input. A bad payload or line gives one message on standard error and an empty\n"
    "reply. A request may be at most FEATHERS_MAX_REQUEST_BYTES bytes (default 256 MiB).\n";

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (!std::strcmp(argv[i], "--version")) {
      std::printf("feather-runprogram %s\n", FEATHERS_VERSION_STRING);
      return 0;
    }
    std::fprintf(stderr, "feather-runprogram: error: unknown argument '%s'\n%s", argv[i], kUsage);
    return 2;
  }
  try {
    const std::size_t max_line =
        feathers::limit_from_env("FEATHERS_MAX_REQUEST_BYTES", feathers::kMaxRequestBytes);
    feathers::RunProgramStats stats;
    if (!feathers::serve_runprogram(stdin, stdout, max_line, report, stats)) {
      report("error: cannot write the reply to standard output (did the renderer exit?)");
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    report(std::string("error: ") + e.what());
  }
  return 1;
}
