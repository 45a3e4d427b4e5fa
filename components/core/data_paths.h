// Where the program finds its data (scenarios, default configurations, launch files, the IDL): an
// installed program in <prefix>/share/foresight beside its <prefix>/bin, found from its own
// executable; a program run from its build tree also in the source tree it was built from.
#pragma once

#include <string>
#include <vector>

namespace foresight {

// Path of the running `foresight` executable (/proc/self/exe; children are started from it).
std::string self_exe();

// The folders searched for data of one kind ("scenarios", "configs", "launch", "idl"), in order:
// <exe>/../share/foresight/<kind> when it exists, then, for the program of a build tree only, the
// source tree's folder of that kind (planner/scenarios, launch, idl).
std::vector<std::string> data_dirs(const std::string& kind);

// `path` when it names an existing file as given (absolute or from the current folder); else the
// first <dir>/<path> or <dir>/<path>.textproto of data_dirs(kind) that exists; "" when none does.
std::string find_data_file(const std::string& kind, const std::string& path);

// find_data_file, or a ConfigError naming the file and every folder searched.
std::string require_data_file(const std::string& kind, const std::string& path);

}  // namespace foresight
