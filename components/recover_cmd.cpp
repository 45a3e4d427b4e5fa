// `foresight recover IN [--out OUT]`: rewrites the readable part of a truncated recording (every
// intact chunk) as a complete indexed MCAP file.
#include <CLI/CLI.hpp>

#include <cstdio>

#include "apps/commands.h"
#include "mcap.h"

namespace foresight::cmd {

int recover(int argc, char** argv) {
  CLI::App app{"Rewrite a truncated recording (recorder killed) as a complete, indexed MCAP file."};
  std::string in, out, compression = "zstd";
  app.add_option("in", in, "damaged MCAP recording")->required();
  app.add_option("--out", out, "output file (default: IN with .recovered.mcap)");
  app.add_option("--compression", compression, "zstd, lz4 or none")->check(CLI::IsMember({"zstd", "lz4", "none"}));
  CLI11_PARSE(app, argc, argv);
  if (out.empty()) {
    const auto dot = in.rfind(".mcap");
    out = (dot == std::string::npos ? in : in.substr(0, dot)) + ".recovered.mcap";
  }
  mcap::WriterOptions o;
  o.compression = mcap::parse_compression(compression);
  const mcap::RecoverResult r = mcap::recover(in, out, o);
  if (r.input.has_footer) {
    std::printf("%s was complete; rewritten to %s (%llu messages)\n", in.c_str(), out.c_str(),
                static_cast<unsigned long long>(r.messages));
  } else {
    std::printf("%s: %s\nrecovered %llu messages from %llu intact chunks to %s\n", in.c_str(), r.input.stop_reason.c_str(),
                static_cast<unsigned long long>(r.messages), static_cast<unsigned long long>(r.input.chunk_count),
                out.c_str());
  }
  const uint64_t indexed = mcap::verify_indexes(out);
  if (indexed != r.messages) {
    std::fprintf(stderr, "foresight recover: %s indexes %llu messages, %llu written\n", out.c_str(),
                 static_cast<unsigned long long>(indexed), static_cast<unsigned long long>(r.messages));
    return 1;
  }
  return 0;
}

}  // namespace foresight::cmd
