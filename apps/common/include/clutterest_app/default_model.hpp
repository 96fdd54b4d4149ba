#pragma once
// Where programs find their files, one lookup for all. The model: --model, then the environment's
// CLUTTEREST_MODEL, then the install prefix's share/clutterest/models/default.clt (the prefix is
// the folder above the executable's bin/), then the source tree's models/default.clt
// (build_paths.hpp). A file named by --model or CLUTTEREST_MODEL is used or reported missing,
// never searched past. run_experiment's plot scripts: the prefix's share/clutterest/plots, then
// the source tree's apps/run_experiment/plots.

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest_app/build_paths.hpp"

namespace clutterest_app {

/// One place looked at, and what named it ("--model", "CLUTTEREST_MODEL", "install prefix",
/// "source tree").
struct DataCandidate {
  std::filesystem::path path;
  std::string origin;
};

/// What to look for, every input explicit (the tests pass fake ones).
struct DataQuery {
  std::string what;                ///< in messages: "model file", "plot scripts folder"
  std::string option_name;         ///< "--model"; "" = the program has no such option
  std::string option;              ///< its value; "" = not given
  std::string env_name;            ///< "CLUTTEREST_MODEL"; "" = none
  std::optional<std::string> env;  ///< its value; nullopt or "" = unset
  std::filesystem::path exe;       ///< the running executable; "" = unknown
  std::filesystem::path share;     ///< relative to <prefix>/share/clutterest
  std::filesystem::path source;    ///< the source tree's copy; "" = none
  bool directory = false;          ///< look for a folder, not a file
};

struct DataLookup {
  std::filesystem::path path;  ///< "" when nothing was found
  std::string origin;          ///< the candidate's origin
  bool named = false;          ///< the option or the environment named it: no search
  std::string what, option_name, env_name;
  std::vector<DataCandidate> tried;

  bool found() const { return !path.empty(); }
  /// One line naming every place looked at.
  std::string error() const {
    if (named) {
      const DataCandidate& c = tried.front();
      std::string m = what + " '" + c.path.string() + "' (" + c.origin + ") not found";
      if (c.origin == env_name) m += "; unset " + env_name + " to use the installed or the source tree's one";
      return m;
    }
    std::string m = "no " + what + " found";
    if (!option_name.empty() || !env_name.empty()) {
      m += " (";
      if (!option_name.empty()) m += "no " + option_name + (env_name.empty() ? "" : ", ");
      if (!env_name.empty()) m += env_name + " unset";
      m += ")";
    }
    m += "; looked at";
    for (std::size_t i = 0; i < tried.size(); ++i)
      m += (i ? ", '" : " '") + tried[i].path.string() + "' (" + tried[i].origin + ")";
    if (tried.empty()) m += " nothing (the executable's folder is unknown)";
    return m;
  }
};

/// The candidates of `q` in search order.
inline std::vector<DataCandidate> data_candidates(const DataQuery& q) {
  if (!q.option.empty()) return {{q.option, q.option_name}};
  if (q.env && !q.env->empty()) return {{*q.env, q.env_name}};
  std::vector<DataCandidate> c;
  if (!q.exe.empty()) {
    const std::filesystem::path prefix = q.exe.lexically_normal().parent_path().parent_path();
    c.push_back({prefix / "share" / "clutterest" / q.share, "install prefix"});
  }
  if (!q.source.empty()) c.push_back({q.source, "source tree"});
  return c;
}

/// The first existing candidate; never throws.
inline DataLookup locate_data(const DataQuery& q) {
  DataLookup r;
  r.what = q.what, r.option_name = q.option_name, r.env_name = q.env_name;
  r.named = !q.option.empty() || (q.env && !q.env->empty());
  r.tried = data_candidates(q);
  for (const DataCandidate& c : r.tried) {
    std::error_code ec;
    if (q.directory ? std::filesystem::is_directory(c.path, ec) : std::filesystem::is_regular_file(c.path, ec)) {
      r.path = c.path;
      r.origin = c.origin;
      break;
    }
  }
  return r;
}

/// The path found; throws clutterest::Error with DataLookup::error() when there is none.
inline std::filesystem::path require_data(const DataQuery& q) {
  const DataLookup r = locate_data(q);
  if (!r.found()) throw clutterest::Error(r.error());
  return r.path;
}

/// The running executable (/proc/self/exe; else argv0 made absolute; else "").
inline std::filesystem::path executable_path(const char* argv0 = nullptr) {
  std::error_code ec;
  std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) {
    exe.clear();
    if (argv0 && *argv0) exe = std::filesystem::absolute(argv0, ec);
    if (ec) exe.clear();
  }
  return exe;
}

/// The environment variable's value; nullopt when unset.
inline std::optional<std::string> env_value(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::optional<std::string>(v) : std::nullopt;
}

/// The model's query: `option` is --model's value ("" = not given).
inline DataQuery model_query(const std::string& option, const char* argv0) {
  DataQuery q;
  q.what = "model file";
  q.option_name = "--model";
  q.option = option;
  q.env_name = "CLUTTEREST_MODEL";
  q.env = env_value("CLUTTEREST_MODEL");
  q.exe = executable_path(argv0);
  q.share = std::filesystem::path("models") / "default.clt";
#ifdef CLUTTEREST_DEFAULT_MODEL
  q.source = CLUTTEREST_DEFAULT_MODEL;
#endif
  return q;
}

inline DataLookup locate_model(const std::string& option, const char* argv0) {
  return locate_data(model_query(option, argv0));
}

/// The model every program with --model uses; throws naming every place looked at.
inline std::string model_path(const std::string& option, const char* argv0) {
  return require_data(model_query(option, argv0)).string();
}

/// run_experiment's gnuplot scripts (a folder; no option, no environment variable).
inline DataQuery plot_scripts_query() {
  DataQuery q;
  q.what = "plot scripts folder";
  q.exe = executable_path();
  q.share = "plots";
#ifdef CLUTTEREST_EXPERIMENT_PLOTS
  q.source = CLUTTEREST_EXPERIMENT_PLOTS;
#endif
  q.directory = true;
  return q;
}

}  // namespace clutterest_app
