#pragma once
// The error wrapper for program mains: `return run_main(argc, argv, body);` turns a
// clutterest::Error into one line "<program>: error: <what>" on stderr and exit code 1, any other
// std::exception into the same line and exit code 2. Parse with parse_args(): --help and
// --version print and end the program with 0, a parse error becomes the same one line (exit 2).

#include <exception>
#include <filesystem>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "clutterest/core/error.hpp"

namespace clutterest_app {

/// --no-freeze: objects at rest stay in Bullet's islands instead of being frozen
/// (PhysicsSettings::freeze_at_rest = false), the physics of every scene made before 2026-12-24.
inline void add_physics_flag(CLI::App& app, bool& no_freeze) {
  app.add_flag("--no-freeze", no_freeze,
               "simulate every object of the heap while any of it moves (Bullet's islands alone), the physics of "
               "scenes made before 2026-12-24 (docs/bullet.md, \"Frozen objects\")");
}

/// --depth-filter and --depth-completion: the frames' processing inside their masks
/// (sensing/depth_processing.hpp, DepthProcessing::for_sensor).
inline void add_depth_flags(CLI::App& app, int& filter_radius, bool& completion) {
  app.add_option("--depth-filter", filter_radius,
                 "px radius of the depth smoothing inside each mask before estimation (sensing/depth_filter.hpp), "
                 "0 = off, -1 = 4 px with a noisy sensor, off with exact depth")
      ->check(CLI::Range(-1, 32))
      ->capture_default_str();
  app.add_flag("--depth-completion", completion,
               "fill the pixels the sensor lost inside each mask from the surface seen around them, before the "
               "filter (sensing/depth_completion.hpp)");
}

/// Parses the command line. Returns false after --help (printed; the caller returns 0); a parse
/// error propagates as CLI::ParseError, which run_main turns into one line.
inline bool parse_args(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --help-all, --version
    app.exit(e);
    return false;
  }
  return true;
}

template <class F>
int run_main(int argc, char** argv, F&& body) {
  const std::string name = argc > 0 && argv && argv[0] ? std::filesystem::path(argv[0]).filename().string() : "program";
  try {
    return body(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return 0;
    std::cerr << name << ": error: " << e.what() << "\n";
    return 2;
  } catch (const clutterest::Error& e) {
    std::cerr << name << ": error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << name << ": error: " << e.what() << "\n";
    return 2;
  } catch (...) {
    std::cerr << name << ": error: unknown exception\n";
    return 2;
  }
}

}  // namespace clutterest_app
