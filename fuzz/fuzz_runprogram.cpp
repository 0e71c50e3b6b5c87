// feather-runprogram's protocol: any bytes as the renderer's requests,
// through serve_runprogram (the line reader with a small line limit, the
// request-line parser, the expansion into the stub Ri layer's RIB writer).
// Every line, whole, too long, or last without its newline, must get exactly
// one reply ending in '\377', and serving must reach the end of the input.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "feathers/runprogram/runprogram.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string input(reinterpret_cast<const char*>(data), size);
  std::size_t lines = 0;
  for (std::size_t i = 0; i < size; ++i) lines += input[i] == '\n';
  if (size > 0 && input.back() != '\n') ++lines;
  std::FILE* in = size ? fmemopen(input.data(), size, "r") : std::tmpfile();
  char* out_data = nullptr;
  std::size_t out_size = 0;
  std::FILE* out = open_memstream(&out_data, &out_size);
  if (!in || !out) fuzz::fail("cannot open the memory streams");
  feathers::RunProgramStats stats;
  std::size_t messages = 0;
  const bool ok = feathers::serve_runprogram(
      in, out, 4096, [&](const std::string&) { ++messages; }, stats);
  std::fclose(in);
  std::fclose(out);
  const std::string reply(out_data, out_size);
  std::free(out_data);
  if (!ok) fuzz::fail("serving stopped before the end of the input");
  if (stats.requests != lines) fuzz::fail("not one reply per line");
  std::size_t ends = 0;
  for (char c : reply) ends += c == feathers::kRunProgramEnd;
  // A reply is RIB text: '\377' never appears in it but as its end.
  if (ends != lines) fuzz::fail("not one \\377 per line");
  if (!reply.empty() && reply.back() != feathers::kRunProgramEnd) fuzz::fail("output after a reply");
  if (messages < stats.refused) fuzz::fail("a refused request without a message");
  return 0;
}
