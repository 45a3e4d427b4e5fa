// `foresight export FILE --csv DIR`: one CSV per topic (header row of field names) for pandas,
// MATLAB or a spreadsheet.
#include <CLI/CLI.hpp>

#include <cstdio>

#include "recording/commands.h"
#include "recording_tools.h"

namespace foresight::cmd {

int export_csv(int argc, char** argv) {
  CLI::App app{"Export a recording as one CSV file per topic."};
  std::string file, dir, topics;
  app.add_option("file", file, "MCAP recording")->required();
  app.add_option("--csv", dir, "output folder")->required();
  app.add_option("--topics", topics, "comma-separated topics (default: all)");
  CLI11_PARSE(app, argc, argv);
  const rec::Recording r = rec::read_recording_for("foresight export", "exporting", file, rec::split_list(topics));
  for (const auto& f : rec::export_csv(r, dir)) std::printf("%s\n", f.c_str());
  return 0;
}

}  // namespace foresight::cmd
