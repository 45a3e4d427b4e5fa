// `foresight recover IN [--out OUT]`: rewrites the readable part of a truncated or damaged recording
// (every intact chunk, also those after a damaged one) as an indexed MCAP file that records what
// was lost (metadata `recovery`).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <set>

#include "mcap.h"
#include "recording.h"
#include "recording/commands.h"

namespace foresight::cmd {

int recover(int argc, char** argv) {
  CLI::App app{"Rewrite a truncated (recorder killed) or damaged recording as an indexed MCAP file saying what was lost."};
  std::string in, out, compression = "zstd", topics;
  double until_s = -1.0;
  int level = 1;
  app.add_option("in", in, "damaged MCAP recording")->required();
  app.add_option("--out", out, "output file (default: IN with .recovered.mcap)");
  app.add_option("--compression", compression, "zstd, lz4 or none")->check(CLI::IsMember({"zstd", "lz4", "none"}));
  app.add_option("--topics", topics, "keep only these comma-separated topics (e.g. to make a small golden file)");
  app.add_option("--until", until_s, "keep only messages logged up to this time, s");
  app.add_option("--zstd-level", level, "zstd compression level (1 fast .. 19 small)");
  CLI11_PARSE(app, argc, argv);
  if (out.empty()) {
    const auto dot = in.rfind(".mcap");
    out = (dot == std::string::npos ? in : in.substr(0, dot)) + ".recovered.mcap";
  }
  mcap::WriterOptions o;
  o.compression = mcap::parse_compression(compression);
  o.zstd_level = level;
  mcap::RecoverFilter filter;
  if (until_s >= 0) filter.until_log_time_ns = static_cast<uint64_t>(until_s * 1e9 + 0.5);
  if (!topics.empty()) {
    std::set<std::string> keep;
    for (const auto& t : rec::split_list(topics)) {
      const rec::TopicInfo* ti = rec::find_topic(t);
      keep.insert(ti ? ti->topic : t);
    }
    filter.keep_channel = [keep](const mcap::Channel& c) { return keep.count(c.topic) > 0; };
  }
  const mcap::RecoverResult r = mcap::recover(in, out, o, filter);
  if (r.input.intact()) {
    // Complete input: a plain (possibly trimmed) rewrite.
    std::printf("%s was complete; rewritten to %s (%llu messages)\n", in.c_str(), out.c_str(),
                static_cast<unsigned long long>(r.messages));
  } else {
    if (!r.input.has_footer) std::printf("%s: truncated: %s\n", in.c_str(), r.input.stop_reason.c_str());
    for (const auto& d : r.input.damage) std::printf("%s: lost %s\n", in.c_str(), mcap::describe(d, r.input).c_str());
    std::printf("recovered %llu messages from %llu intact chunks to %s", static_cast<unsigned long long>(r.messages),
                static_cast<unsigned long long>(r.input.chunk_count), out.c_str());
    if (r.input.has_summary)
      std::printf(" (lost %llu of %llu chunks, %llu of %llu messages)", static_cast<unsigned long long>(r.input.lost_chunks()),
                  static_cast<unsigned long long>(r.input.summary_chunks),
                  static_cast<unsigned long long>(r.input.lost_messages()),
                  static_cast<unsigned long long>(r.input.summary_messages));
    std::printf("; its metadata `%s` says so\n", mcap::kRecoveryMetadata);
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
